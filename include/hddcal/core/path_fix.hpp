// A coil located by the tracker at a surveyed position: one row of FIXES.csv
// (docs/model.md, "One trajectory from surveys and coil fixes"), the measurement that path fusion conditions a bore path on.
#pragma once

#include <Eigen/Core>
#include <string>

namespace hddcal {

/// The farthest a tracker locates a coil (m): the dipole field falls as 1/r³, and at 40 m it is
/// near the fluxgates' noise; a relative position beyond 100 m is a unit mix-up (mm for m), not
/// a fix.
inline constexpr double kMaxTrackingRangeM = 100.0;

/// One located coil (a FIXES.csv row).
struct PathFix {
  double md_m = 0.0;          ///< the unit's measured depth when the coil was located (m)
  std::string md_text;        ///< as written, for output
  std::string source;         ///< the file it was read from (empty: none)
  int line = 0;               ///< its line in the input (0: none)
  int md_column = 0;          ///< the column of its md there
  Eigen::Vector3d coil_N = Eigen::Vector3d::Zero();  ///< the coil's surveyed position: north, east, TVD (m)
  double coil_sigma_m = 0.0;  ///< the coil position's own 1σ per axis (m)
  Eigen::Vector3d rel_N = Eigen::Vector3d::Zero();  ///< coil − unit from the tracker: north, east, down (m)
  Eigen::Matrix3d rel_covariance_N = Eigen::Matrix3d::Zero();  ///< its covariance (m²)
};

/// A ranging fix between two bores (RANGING.csv, docs/intersect.md): bore A's unit located the
/// coil in bore B's BHA.
struct RangingFix {
  double md_a = 0.0, md_b = 0.0;  ///< A's md at the fix, the coil's md in B (m)
  std::string md_a_text;          ///< as written, for output
  std::string source;             ///< the file it was read from (empty: none)
  int line = 0;                   ///< its line there (0: none)
  /// The coil relative to A's unit, turned to true north with A's own orientation: N, E, down (m).
  Eigen::Vector3d rel_N = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rel_covariance_N = Eigen::Matrix3d::Zero();  ///< its covariance (m²)
  /// Which orientation of A turned the vector to north. `Station`: the survey station's (the
  /// vector shares that station's attitude errors, random ones included). `Epoch`: the unit's own
  /// at the ranging epoch, from its readings there (the tracker's, `track --ranging-out`): it
  /// shares the station's systematic errors (the calibration, the reference, the interference)
  /// but not its random ones, and its own noise is in rel_covariance_N.
  enum class Attitude { Station, Epoch } attitude = Attitude::Station;
};

}  // namespace hddcal
