// Tracking logs (formats.md, "Tracking log"): the raw samples the unit records while the coil
// is switched, read epoch by epoch in constant memory.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/recording.hpp"
#include "hddcal/io/plausibility.hpp"

namespace hddcal {

/// The samples of one epoch (the unit still, the coil switched).
struct EpochSamples {
  std::string epoch;             ///< the `epoch` column's text, or the window's number
  std::size_t first_line = 0;    ///< of its first sample in the file
  std::vector<double> time_s;    ///< per sample, increasing
  std::vector<std::vector<Eigen::Vector3d>> readings;  ///< [sample][triad] (mg, nT)
  std::vector<int> coil_state;   ///< per sample −1, 0, +1, where the log has the column; else empty
  std::optional<Eigen::Vector3d> moment_N;  ///< coil_m_n/e/d of its first sample (A·m²), where present
  /// The mean of its samples' temperature_c (°C), where the log has the column and a value.
  std::optional<double> temperature_c;
  /// The unit's measured depth (m) while it recorded the epoch: the `md_m` column, where the log
  /// has it (the same on every sample of the epoch: the unit stands still).
  std::optional<double> md_m;
};

/// Reads a tracking log: `on_header` once with the triads (acc first, then mag1…magN), then
/// `on_epoch` for every epoch in file order. Epochs come from the `epoch` column, or, with
/// `window_s` > 0 and no such column, from consecutive windows of that length. Every reading
/// is checked as the other readers check them (per sample against the sensor's range; the
/// median unit check per epoch). An `md_m` column, where present, gives each epoch's md: a
/// number within 0–100 km, the same on every sample of an epoch. Throws InputError
/// (file:line:column).
void read_tracking_log(const std::filesystem::path& path, double window_s,
                       const std::function<void(const std::vector<Triad>&, bool has_coil_state)>& on_header,
                       const std::function<void(const EpochSamples&)>& on_epoch, const ReadOptions& options = {});

/// True when `path`'s header has a `time_s` column and no `coilK_*` columns (a tracking log,
/// not a tracking recording of half-sums and half-differences).
bool is_tracking_log(const std::filesystem::path& path);

}  // namespace hddcal
