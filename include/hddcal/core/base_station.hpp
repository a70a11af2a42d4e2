// A base station's record of the Earth's field over time (a geomagnetic observatory's IAGA-2002
// file, or the crew's own magnetometer near the entry): per sample its time and the field's
// vector in true north, east, down, or its total alone (docs/site-field.md).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace hddcal {

struct BaseStationRecord {
  std::string source;            ///< the file(s) it was read from
  std::string station, code;     ///< "Boulder", "BOU"
  double latitude_deg = 0.0, longitude_deg = 0.0, elevation_m = 0.0;  ///< geodetic, east positive
  std::string reported;          ///< the elements as recorded ("HDZF", "HEZF", "XYZF", "F")
  std::string data_type;         ///< variation, provisional, quasi-definitive, definitive
  /// The baseline declination a variation file's H and D/E are along and across (rad east),
  /// where the file names one; already applied to `field_NED_nT`.
  std::optional<double> baseline_declination_rad;
  double interval_s = 0.0;       ///< the samples' spacing (60 for minute files, 1 for second)
  std::vector<double> time_s;    ///< per sample: seconds since 1970-01-01T00:00:00Z, increasing
  /// Per sample the field in true north, east, down (nT; a variation file's values are about its
  /// baseline, so only differences mean anything); NaN where missing or not recorded.
  std::vector<Eigen::Vector3d> field_NED_nT;
  std::vector<double> total_nT;  ///< per sample F (nT); NaN where missing or not recorded
  bool has_vector() const;       ///< any sample with its whole vector
};

/// The vector's change from time `t0_s` to `t_s` (nT, true north, east, down), each linear
/// between its bracketing samples. Throws ArgumentError naming the time when either lies outside
/// the record, or where the samples around it are missing for longer than 5 intervals (a gap).
Eigen::Vector3d field_variation_nT(const BaseStationRecord& record, double t0_s, double t_s);
/// The same of the total field F (nT).
double total_variation_nT(const BaseStationRecord& record, double t0_s, double t_s);

}  // namespace hddcal
