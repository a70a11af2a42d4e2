// Output files that appear whole or not at all: each written to a temporary beside it, then
// renamed into place.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hddcal {

/// Writes `text` to `path` atomically: a temporary file beside it, renamed on success.
void write_file_atomic(const std::filesystem::path& path, std::string_view text);
/// Writes several files all or none: each to a temporary beside it, then, when every one is
/// written, renamed into place (a failed write leaves every target as it was).
void write_files_atomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files);

}  // namespace hddcal
