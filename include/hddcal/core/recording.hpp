// A recording of the calibration procedure: one row per static position (formats.md,
// "Procedure recording"), readings per triad in the triad's own unit (mg or nT).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hddcal {

/// What a step of the procedure is (the `rotation` column of formats.md, conventions.md): a
/// position of one of the two rotations of the whole unit, or a shot at a free orientation.
enum class StepKind {
  Roll,     ///< a step of a turn about the housing axis: f_H = Tx(φ) f_W
  Azimuth,  ///< a step of a turn about the (nearly) vertical turntable axis: f_H ≈ Tz(ψ) f_W
  Static,   ///< a static shot at a free orientation (no rotation shared with other steps)
};

enum class TriadKind { Accelerometer, Magnetometer };

/// "roll", "azimuth", "static": the names of the `rotation` column.
const char* to_string(StepKind r);
const char* to_string(TriadKind k);
/// The step kind of a `rotation` column's text (any case); unset for any other text.
std::optional<StepKind> step_kind_from_string(std::string_view text);

/// Typical white noise of one reading per component, for weights before the noise is
/// estimated and for the first guess of step angles: 1 mg (MEMS accelerometer), 10 nT
/// (fluxgate magnetometer, the paper's unit).
constexpr double kTypicalAccNoise_mg = 1.0;
constexpr double kTypicalMagNoise_nT = 10.0;
constexpr double typical_noise(TriadKind k) {
  return k == TriadKind::Accelerometer ? kTypicalAccNoise_mg : kTypicalMagNoise_nT;
}
/// Typical magnitude of the sensed field (1 g = 1000 mg; an Earth's field of 50,000 nT).
constexpr double kTypicalGravity_mg = 1000.0;
constexpr double kTypicalEarthField_nT = 50000.0;
constexpr double typical_field(TriadKind k) {
  return k == TriadKind::Accelerometer ? kTypicalGravity_mg : kTypicalEarthField_nT;
}

/// One tri-axial sensor of the unit, named by its column prefix (`acc`, `mag1`, ...).
struct Triad {
  std::string name;
  TriadKind kind = TriadKind::Magnetometer;
  /// Unit of the readings: "mg" for the accelerometer, "nT" for magnetometers.
  std::string unit() const { return kind == TriadKind::Accelerometer ? "mg" : "nT"; }
};

/// One static position of the procedure.
struct Step {
  StepKind rotation = StepKind::Roll;
  std::string group;                     ///< roll group label; empty without the column
  int index = 0;                         ///< order within its rotation (and group), from 0
  std::optional<double> nominal_deg;     ///< nominal rotation angle (deg); approximate only
  std::optional<double> time_s;          ///< time of the step (s), where recorded
  /// The step's time in UTC (s since 1970-01-01T00:00:00Z): a `time_utc` column, or `time_s`
  /// with the recording's start (set_start_utc). What a base station's variation is taken at.
  std::optional<double> time_utc_s;
  std::optional<double> temperature_c;   ///< the unit's temperature (°C), where recorded
  std::vector<Eigen::Vector3d> readings; ///< per triad, in Recording::triads order (mg or nT)
  std::size_t line = 0;                  ///< 1-based line in the source file; 0 if synthetic
};

/// A whole procedure recording. Steps are kept sorted by (rotation, group, index).
struct Recording;
/// Every step of `recording` with a `time_s` and no UTC time gets start_utc_s + time_s (s since
/// 1970). Throws ArgumentError when no step has a time_s to place.
void set_start_utc(Recording& recording, double start_utc_s);

struct Recording {
  std::string source;          ///< file name, or a description for synthetic recordings
  std::vector<Triad> triads;   ///< the accelerometer first, then the magnetometers in order
  std::vector<Step> steps;

  /// Index of the accelerometer in `triads` (throws ArgumentError if there is none).
  std::size_t accelerometer() const;
  /// Indices of the magnetometers in `triads`.
  std::vector<std::size_t> magnetometers() const;
  /// Indices into `steps` of the steps of one rotation, in recording order.
  std::vector<std::size_t> steps_of(StepKind r) const;
  /// Sorts the steps by (rotation, group, index).
  void sort_steps();
};

}  // namespace hddcal
