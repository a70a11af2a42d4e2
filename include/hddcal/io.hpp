// Reading and writing the files of formats.md. Every reader throws InputError naming the file,
// the line and the column of the first problem; no reader modifies its input. Writers go
// through a temporary file renamed into place, so a failure never leaves a partial output.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hddcal/calibration.hpp"
#include "hddcal/recording.hpp"

namespace hddcal {

/// Plausibility limits used by the reader to catch readings in the wrong unit.
struct ReadOptions {
  /// Median |acc| must lie in this range (mg); 1 g = 1000 mg.
  double min_gravity_mg = 500.0, max_gravity_mg = 2000.0;
  /// Median |mag| must lie in this range (nT); the Earth's field is 22,000–67,000 nT.
  double min_field_nT = 5000.0, max_field_nT = 200000.0;
};

/// Parses a procedure recording (formats.md) from text; `source` names it in errors.
Recording parse_procedure(std::string_view text, const std::string& source,
                          const ReadOptions& options = {});
/// Reads a procedure recording from a file.
Recording read_procedure(const std::filesystem::path& path, const ReadOptions& options = {});

/// Any recording with accelerometer and magnetometer columns (a procedure or a tracking
/// recording, formats.md): the triads `acc`, `magK` and, where present, the coil-field triads
/// `coilK` (kind Magnetometer, named "coilK"), plus the identifying columns kept as text.
struct SensorLog {
  std::string source;
  std::vector<Triad> triads;       ///< acc, mag1..magN (the recording's triads)
  std::vector<std::string> coils;  ///< coil1..coilN present (half-difference readings)
  std::vector<std::string> id_names;  ///< of rotation, group, step, epoch: those present
  struct Row {
    std::size_t line = 0;
    std::vector<std::string> ids;              ///< parallel to id_names
    std::vector<Eigen::Vector3d> readings;     ///< parallel to triads
    std::vector<Eigen::Vector3d> coil;         ///< parallel to coils
    std::optional<Eigen::Vector3d> coil_moment_N;  ///< coil_m_n, coil_m_e, coil_m_d (A·m²)
  };
  std::vector<Row> rows;
};
SensorLog parse_sensor_log(std::string_view text, const std::string& source);
SensorLog read_sensor_log(const std::filesystem::path& path);

/// True coil positions of a simulated tracking recording (m, N), in epoch order: a JSON array
/// of objects with `north_m`, `east_m`, `down_m` (the layout of the shared examples'
/// `*.tracking.truth.json`).
std::vector<Eigen::Vector3d> parse_tracking_truth(std::string_view text, const std::string& source);
std::vector<Eigen::Vector3d> read_tracking_truth(const std::filesystem::path& path);

/// Writes `text` to `path` atomically: a temporary file beside it, renamed on success.
void write_file_atomic(const std::filesystem::path& path, std::string_view text);
/// Writes several files all or none: each to a temporary beside it, then, when every one is
/// written, renamed into place (a failed write leaves every target as it was).
void write_files_atomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files);

/// The calibration result as JSON (format "hddcal.calibration.v1", formats.md) plus the
/// diagnostics an engineer needs to trust it.
std::string calibration_to_json(const Calibration& calibration, const Recording* recording = nullptr);
/// Parses a calibration JSON (the required keys of formats.md; extra keys are ignored).
Calibration calibration_from_json(std::string_view text, const std::string& source);
Calibration read_calibration(const std::filesystem::path& path);

}  // namespace hddcal
