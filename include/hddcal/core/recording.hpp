// A recording of the calibration procedure: one row per static position (formats.md,
// "Procedure recording"), readings per triad in the triad's own unit (mg or nT).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace hddcal {

/// What the whole unit did between the steps of a rotation (conventions.md).
enum class Rotation {
  Roll,     ///< a turn about the housing axis: f_H = Tx(φ) f_W
  Azimuth,  ///< a turn about the (nearly) vertical turntable axis: f_H ≈ Tz(ψ) f_W
  Static,   ///< a free orientation
};

enum class TriadKind { Accelerometer, Magnetometer };

const char* to_string(Rotation r);
const char* to_string(TriadKind k);

/// One tri-axial sensor of the unit, named by its column prefix (`acc`, `mag1`, ...).
struct Triad {
  std::string name;
  TriadKind kind = TriadKind::Magnetometer;
  /// Unit of the readings: "mg" for the accelerometer, "nT" for magnetometers.
  std::string unit() const { return kind == TriadKind::Accelerometer ? "mg" : "nT"; }
};

/// One static position of the procedure.
struct Step {
  Rotation rotation = Rotation::Roll;
  std::string group;                     ///< roll group label; empty without the column
  int index = 0;                         ///< order within its rotation (and group), from 0
  std::optional<double> nominal_deg;     ///< nominal rotation angle (deg); approximate only
  std::optional<double> time_s;          ///< time of the step (s), where recorded
  std::vector<Eigen::Vector3d> readings; ///< per triad, in Recording::triads order (mg or nT)
  std::size_t line = 0;                  ///< 1-based line in the source file; 0 if synthetic
};

/// A whole procedure recording. Steps are kept sorted by (rotation, group, index).
struct Recording {
  std::string source;          ///< file name, or a description for synthetic recordings
  std::vector<Triad> triads;   ///< the accelerometer first, then the magnetometers in order
  std::vector<Step> steps;

  /// Index of the accelerometer in `triads` (throws ArgumentError if there is none).
  std::size_t accelerometer() const;
  /// Indices of the magnetometers in `triads`.
  std::vector<std::size_t> magnetometers() const;
  /// Indices into `steps` of the steps of one rotation, in recording order.
  std::vector<std::size_t> steps_of(Rotation r) const;
  /// Sorts the steps by (rotation, group, index).
  void sort_steps();
};

}  // namespace hddcal
