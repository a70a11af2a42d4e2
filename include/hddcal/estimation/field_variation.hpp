// The Earth's field's variation during a calibration procedure (docs/site-field.md): removed
// with a base station's record, or, without one, detected in the fit's residuals.
//
// The model: the field seen at step i is B₀ + ΔB(tᵢ), ΔB the base station's change since the
// procedure's first step (true north, east, down). The unit's own readings at the step give its
// orientation against the local vertical and magnetic north (the calibrated accelerometer and
// magnetometers: the TRIAD frame), so ΔB is turned into the housing at each step without the
// turntable's heading; only the declination (true to magnetic north) is needed, and a few
// degrees of it change the correction by |ΔB_h| sin(error): 0.1 nT per degree at 6 nT, the
// typical horizontal change of a quiet hour. Each magnetometer's reading becomes
// m − C K ΔB_H (sensor frame) and the unit is calibrated again on the corrected readings.
// A base station of F alone (an Overhauser) corrects the magnitude: ΔF along the reading's own
// field.
#pragma once

#include <optional>
#include <string>

#include "hddcal/core/base_station.hpp"
#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/io/sensor_log.hpp"

namespace hddcal {

struct FieldVariationOptions {
  /// The base station's record (not owned); nullptr: none, and the fit is only tested for a
  /// field that varied (field_varied_flag).
  const BaseStationRecord* base_station = nullptr;
  /// The declination (deg, east positive) that turns the base station's true-north variation
  /// to magnetic north at the site. Unset: the direction of the base station's own horizontal
  /// field at the procedure's start (an observatory's D; a variation file turned by its DECBAS).
  std::optional<double> declination_deg;
  /// The field_varied test's false-alarm rate on a constant field.
  double alpha = 1e-3;
  /// Throws ArgumentError for a declination not finite or beyond ±180°, α outside (0, 0.5).
  void validate() const;
};

/// `recording` with the base station's variation since its first timed step removed from
/// every magnetometer reading, turned at each step by the orientation `calibration` (a fit of
/// the same recording) reads from it. `summary` (if given) gets what was removed. Throws
/// ArgumentError when a step has no UTC time (time_utc, or time_s with a start) or the
/// record does not cover a step's time (field_variation_nT's refusals, naming it).
Recording remove_field_variation(const Recording& recording, const Calibration& calibration,
                                 const FieldVariationOptions& options, FieldVariationSummary* summary = nullptr);

/// A survey recording (the stations of a run) with the base station's variation since
/// `reference_utc_s` removed from every magnetometer reading, as remove_field_variation does
/// for a procedure: each row turned by its own calibrated readings. `range_nT` (if given) gets
/// the largest change removed. Throws ArgumentError naming a row without a time (time_utc) or
/// a record that does not cover the rows.
SensorLog remove_field_variation(const SensorLog& log, const Calibration& calibration, const FieldVariationOptions& options,
                                 double reference_utc_s, double* range_nT = nullptr);

/// The test for a field that varied during the procedure, on a fit without a base station: the
/// whitened residuals regressed on a drift of the field in W common to the magnetometers (per
/// turn a constant and a slope in time: 12 unknowns), that design first projected off the fit's
/// own Jacobian (what the fit absorbs: a field turning about a step's axis is that step's angle,
/// so the azimuth turn's change of declination is invisible; the roll turn's change along its
/// axis and every change of magnitude are not). The flag field_varied when the residuals' χ² on
/// what is left exceeds its 1 − α quantile (its degrees of freedom: that part's rank, about 7),
/// with the drift seen in nT. A score test: a constant field gives χ² of those degrees. Its
/// reach is the readings' noise: with 3 nT per step it flags Boulder's active hour (38 nT), with
/// 10 nT not (the angles then move by 0.003°, within their σ). The rotations model's fit only
/// (it predicts each step); steps without a time, or another model, give no test (nullopt).
std::optional<QualityFlag> field_varied_flag(const Recording& recording, const Calibration& calibration,
                                             double alpha = 1e-3);

}  // namespace hddcal
