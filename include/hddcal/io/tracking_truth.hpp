// The truth file of a simulated tracking recording (the shared examples' *.tracking.truth.json).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hddcal {

/// True coil positions of a simulated tracking recording (m, N), in epoch order: a JSON array
/// of objects with `north_m`, `east_m`, `down_m` (the layout of the shared examples'
/// `*.tracking.truth.json`), or an object with such an array under "epochs" (the tracking
/// logs' `*.tracklog.truth.json`).
std::vector<Eigen::Vector3d> parse_tracking_truth(std::string_view text, const std::string& source);
std::vector<Eigen::Vector3d> read_tracking_truth(const std::filesystem::path& path);

}  // namespace hddcal
