// A survey tool model for one calibrated unit: the ISCWSA sensor terms from the unit's own
// calibration, every other term from a base model.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/error_model.hpp"

namespace hddcal {

struct ToolModelOptions {
  /// Add a random (R) twin of every bias term for the readings' noise at a station (the
  /// calibration's noise σ per reading): code + "-R".
  bool noise_terms = true;
  /// AMIL's magnitude (nT) where a run's interference estimate sized it: the 1σ of the mean
  /// magnetometer's axial field the estimate leaves (what the correction did not remove),
  /// instead of the base's generic value (Rev5: 220 nT). Unset: the base's.
  std::optional<double> axial_interference_nT;
  /// The declination's 1σ (rad) where the site's reference gives it (a model's error model):
  /// DEC-U takes it, and the base's other global declination terms (DEC-OS/OH/OI, DBH-*), which
  /// the reference's σ already holds, are set to 0. Unset: the base's.
  std::optional<double> declination_sigma_rad;
  /// The declination's random error from station to station (rad) where a base station's record
  /// removed the field's variation from every station: DECR takes what the removal leaves, and
  /// DBHR (the same variation through the horizontal field), which it then holds, is set to 0.
  /// Unset: the base's (Rev5: DECR 0.1°, DBHR 3000 deg·nT: an unmeasured variation).
  std::optional<double> random_declination_sigma_rad;
  /// The depth reference's random error per station (m): DRFR takes it. ISCWSA's 0.35 m is a
  /// rig's depth reference; an HDD rig's md is a count of rods and the carriage's place when
  /// the station is read (centimetres). Unset: the base's.
  std::optional<double> depth_reference_sigma_m;
  /// The housing's tilt against the hole from station to station (rad), random, high side and
  /// laterally: terms XYMR-H and XYMR-L (Type Align). The base's XYM3/XYM4 act across a
  /// horizontal hole's axis only through cos I (none at I = 90°), and XYM1/XYM2 and SAG(E)
  /// are systematic: a horizontal bore's tilt changing rod to rod is none of them. Unset: none.
  std::optional<double> tool_tilt_sigma_rad;
  /// Throws ArgumentError for an axial interference σ not finite and ≥ 0 (nT, at most 10⁵), a
  /// declination σ (either) not within 0…π/2, a depth σ not within 0…10 m, a tilt σ not within 0…5°.
  void validate() const;
};

/// What each replaced term was set from, for the report and the note.
struct ToolModelTerm {
  std::string code;
  double base_magnitude = 0.0, own_magnitude = 0.0;  ///< in the term's unit
  std::string unit, from;                             ///< `from`: the calibration's quantity
};

struct ToolModel {
  ErrorModel model;
  std::vector<ToolModelTerm> replaced;
};

/// The unit's tool model: `base` with its sensor terms' magnitudes replaced by the
/// calibration's 1σ (the unit's axes: housing x is the tool's z, housing y and z its x and y):
/// - ABZ, ABXY-TI1S/2S: the accelerometer's offset σ along x, and the RMS of y and z (mg →
///   m/s²); MBZ, MBXY-TI1S/2S: the same of the mean magnetometer (survey's azimuth is from
///   the mean of the magnetometers: σ of the mean of independent offsets).
/// - ASZ, ASXY-TI1S/2S/3S, MSZ, MSXY-TI1S/2S/3S: the σ of the sensitivities (K's diagonal),
///   where the calibration estimated K; otherwise the base's (the scalar calibration was
///   done elsewhere, and its accuracy is the base's claim).
/// - XYM1, XYM2, XYM3(E), XYM4(E) stay the base's (the tool in the hole: its axis against
///   the borehole's, which the calibration does not measure); beside each a term of the same
///   weighting and propagation, code + "-CAL", Type Sensor, at the RMS σ of the calibrated axis
///   tilts (γ, δ) of the accelerometer and the mean magnetometer: the sensors' residual
///   misalignment to the housing, which turns the measured attitude (and a coil's fix with it).
/// Throws ArgumentError when the calibration has no covariance or no accelerometer or
/// magnetometer.
ToolModel tool_error_model(const Calibration& calibration, const ErrorModel& base, const ToolModelOptions& options = {});

}  // namespace hddcal
