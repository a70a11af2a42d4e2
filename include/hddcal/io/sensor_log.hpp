// Recordings with accelerometer and magnetometer columns of any kind (procedure, tracking,
// survey stations): the reader. Throws InputError (file:line:column).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hddcal/core/recording.hpp"
#include "hddcal/io/plausibility.hpp"

namespace hddcal {

/// Any recording with accelerometer and magnetometer columns (a procedure or a tracking
/// recording, formats.md): the triads `acc`, `magK` and, where present, the coil-field triads
/// `coilK` (kind Magnetometer, named "coilK"), plus the identifying columns kept as text.
struct SensorLog {
  std::string source;
  std::vector<Triad> triads;       ///< acc, mag1..magN (the recording's triads)
  std::vector<std::string> coils;  ///< coil1..coilN present (half-difference readings)
  std::vector<std::string> id_names;  ///< of rotation, group, step, epoch, station, md_m, direction: those present
  struct Row {
    std::size_t line = 0;
    std::vector<std::string> ids;              ///< parallel to id_names
    std::vector<Eigen::Vector3d> readings;     ///< parallel to triads
    std::vector<Eigen::Vector3d> coil;         ///< parallel to coils
    std::optional<Eigen::Vector3d> coil_moment_N;  ///< coil_m_n, coil_m_e, coil_m_d (A·m²)
    std::optional<double> temperature_c;           ///< temperature_c (°C), where given
    std::optional<double> time_utc_s;              ///< time_utc (s since 1970), where given
    std::optional<double> time_s;                  ///< time_s (s, from a start the file does not give), where given
  };
  std::vector<Row> rows;
};
/// Every reading is checked as the procedure reader checks it (io/plausibility.hpp): per
/// reading against its sensor's range, per triad the median against its unit's.
SensorLog parse_sensor_log(std::string_view text, const std::string& source, const ReadOptions& options = {});
SensorLog read_sensor_log(const std::filesystem::path& path, const ReadOptions& options = {});
/// The median of the rows' UTC times (s since 1970); unset when no row has one.
std::optional<double> median_time_utc(const SensorLog& log);

}  // namespace hddcal
