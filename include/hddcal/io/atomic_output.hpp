// Output files that appear whole or not at all: each written to a temporary beside it, then
// renamed into place.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hddcal {

/// Writes `text` to `path` atomically: a temporary file beside it, renamed on success.
void write_file_atomic(const std::filesystem::path& path, std::string_view text);
/// Writes several files all or none: each to a temporary beside it (with the mode of the file
/// it replaces), then, when every one is written and `proceed` (if given) still says yes,
/// renamed into place. A failure at any point leaves every target as it was and no temporary
/// behind; `proceed` saying no throws Interrupted. A symbolic link is written through (the
/// link stays); a directory, a non-regular or a read-only target is refused (InputError).
void write_files_atomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files,
                        const std::function<bool()>& proceed = {});

/// Refuses (InputError naming the output) an output that is one of the inputs (the same file,
/// through any path or link) or is named twice. Empty inputs are skipped.
void check_distinct_paths(const std::vector<std::filesystem::path>& inputs,
                          const std::vector<std::filesystem::path>& outputs);

}  // namespace hddcal
