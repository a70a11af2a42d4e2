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
/// behind; `proceed` saying no throws Interrupted, and what it throws passes through the same
/// way. The old files are kept as hard links until every rename has succeeded, or as copies
/// where the file system has no hard links. A symbolic link is written through (the link
/// stays); a directory, a non-regular or a read-only target is refused (InputError).
void write_files_atomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files,
                        const std::function<bool()>& proceed = {});

/// Writes the files `named` (name → text) into the folder `dir`, all or none
/// (write_files_atomic), creating it where absent; `stale` names files a command writes into
/// such a folder that this run did not: removed once the rest is in place, so that the folder
/// holds only this run's files. A folder this call created is removed again on failure. Throws
/// InputError where `dir` exists and is not a folder.
void write_out_dir(const std::filesystem::path& dir, const std::vector<std::pair<std::string, std::string>>& named,
                   const std::vector<std::string>& stale = {}, const std::function<bool()>& proceed = {});

namespace detail {
/// Faults forced on write_files_atomic, for tests of its failure paths: hard links refused
/// (as on file systems without them), and the rename of the file at `fail_rename_at` failing.
struct AtomicWriteFaults {
  bool no_hard_links = false;
  std::optional<std::size_t> fail_rename_at;
};
/// The faults in force (none by default); set by tests only.
AtomicWriteFaults& atomic_write_faults();
}  // namespace detail

/// Refuses (InputError naming the output) an output that is one of the inputs (the same file,
/// through any path or link) or is named twice. Empty inputs are skipped.
void check_distinct_paths(const std::vector<std::filesystem::path>& inputs,
                          const std::vector<std::filesystem::path>& outputs);

}  // namespace hddcal
