// Atomic output: see hddcal/io/atomic_output.hpp.
#include "hddcal/io/atomic_output.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <algorithm>
#include <random>

#include "hddcal/core/errors.hpp"

#include <functional>

namespace hddcal {

namespace {

namespace fs = std::filesystem;

/// Where an output really goes: through a symbolic link to its target (the link is kept).
fs::path resolved(const fs::path& path) {
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(path, ec))) {
    const fs::path target = fs::read_symlink(path, ec);
    if (!ec) return target.is_absolute() ? target : path.parent_path() / target;
  }
  return path;
}

/// Refuses a target that is a directory or another non-regular file, or a read-only file.
void check_target(const fs::path& shown, const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return;  // a new file
  if (fs::is_directory(st)) throw InputError(shown.string(), 0, 0, "cannot write: is a directory");
  if (!fs::is_regular_file(st)) throw InputError(shown.string(), 0, 0, "cannot write: not a regular file");
  if ((st.permissions() & fs::perms::owner_write) == fs::perms::none)
    throw InputError(shown.string(), 0, 0, "cannot write: the file is read-only");
}

}  // namespace

detail::AtomicWriteFaults& detail::atomic_write_faults() {
  static AtomicWriteFaults faults;
  return faults;
}

namespace {

/// The old files kept beside their temporaries until every rename has succeeded: as hard links,
/// or as copies where the file system has none; a file whose old content cannot be kept is not
/// replaced (InputError). Per file whether it had one; the backups appended to `backups`.
std::vector<bool> keep_old_files(const std::vector<std::pair<fs::path, std::string>>& files, const std::vector<fs::path>& targets,
                                 const std::vector<fs::path>& temps, std::vector<fs::path>& backups,
                                 const detail::AtomicWriteFaults& faults) {
  std::vector<bool> had_old(files.size(), false);
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code ec;
    fs::path backup = temps[i];
    backup += ".old";
    if (!fs::exists(targets[i], ec)) continue;
    if (faults.no_hard_links) ec = std::make_error_code(std::errc::operation_not_permitted);
    else fs::create_hard_link(targets[i], backup, ec);
    if (ec) {
      ec.clear();
      fs::copy_file(targets[i], backup, fs::copy_options::overwrite_existing, ec);
    }
    if (ec) throw InputError(files[i].first.string(), 0, 0, "cannot keep the old file while writing: " + ec.message());
    backups.push_back(backup), had_old[i] = true;
  }
  return had_old;
}

}  // namespace

void check_distinct_paths(const std::vector<fs::path>& inputs, const std::vector<fs::path>& outputs) {
  auto same = [](const fs::path& a, const fs::path& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(resolved(a), ec) == fs::weakly_canonical(resolved(b), ec);
  };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    for (const auto& in : inputs)
      if (!in.empty() && same(in, outputs[i]))
        throw InputError(outputs[i].string(), 0, 0, fmt::format("the output would overwrite the input {}", in.string()));
    for (std::size_t j = 0; j < i; ++j)
      if (same(outputs[j], outputs[i]))
        throw InputError(outputs[i].string(), 0, 0, "named twice as an output");
  }
}

void write_files_atomic(const std::vector<std::pair<fs::path, std::string>>& files,
                        const std::function<bool()>& proceed) {
  std::random_device rd;
  std::vector<fs::path> targets, temps, backups;
  auto discard = [&] {
    std::error_code ignored;
    for (const auto& t : temps) fs::remove(t, ignored);
    for (const auto& b : backups) fs::remove(b, ignored);
  };
  for (const auto& [path, text] : files) {
    targets.push_back(resolved(path));
    check_target(path, targets.back());
  }
  // Every file to a temporary beside its target first, with the old file's mode.
  for (std::size_t i = 0; i < files.size(); ++i) {
    const fs::path& target = targets[i];
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    const fs::path tmp = dir / fmt::format(".{}.{:08x}.tmp", target.filename().string(), rd());
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      const std::string why = std::strerror(errno);
      discard();
      throw InputError(files[i].first.string(), 0, 0, "cannot write: " + why);
    }
    temps.push_back(tmp);
    out.write(files[i].second.data(), static_cast<std::streamsize>(files[i].second.size()));
    out.close();
    std::error_code ec;
    const fs::file_status old = fs::status(target, ec);
    if (!ec && fs::exists(old)) fs::permissions(tmp, old.permissions(), ec);
    if (!out) {
      discard();
      throw InputError(files[i].first.string(), 0, 0, "cannot write: I/O error");
    }
  }
  try {
    if (proceed && !proceed()) throw Interrupted();
  } catch (...) {
    discard();
    throw;
  }
  const detail::AtomicWriteFaults& faults = detail::atomic_write_faults();
  std::vector<bool> had_old;
  try {
    had_old = keep_old_files(files, targets, temps, backups, faults);
  } catch (...) {
    discard();
    throw;
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code ec;
    if (faults.fail_rename_at == i) ec = std::make_error_code(std::errc::no_space_on_device);
    else fs::rename(temps[i], targets[i], ec);
    if (!ec) continue;
    // Put back what was replaced so far, then report.
    std::size_t b = 0;
    for (std::size_t j = 0; j < i; ++j) {
      std::error_code ignored;
      if (had_old[j]) fs::rename(backups[b], targets[j], ignored);
      else fs::remove(targets[j], ignored);
      b += had_old[j];
    }
    temps.erase(temps.begin(), temps.begin() + static_cast<std::ptrdiff_t>(i));
    discard();
    throw InputError(files[i].first.string(), 0, 0, "cannot write: " + ec.message());
  }
  temps.clear();
  discard();
}

void write_out_dir(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& named,
                   const std::vector<std::string>& stale, const std::function<bool()>& proceed) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  const bool existed = fs::exists(st);
  if (existed && !fs::is_directory(fs::status(dir, ec)))
    throw InputError(dir.string(), 0, 0,
                     fs::is_symlink(st) ? "OUT_DIR is a link to no folder" : "OUT_DIR exists and is not a folder");
  std::vector<std::pair<fs::path, std::string>> files;
  for (const auto& [name, text] : named) files.emplace_back(dir / name, text);
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), 0, 0, "cannot create the folder: " + ec.message());
  try {
    write_files_atomic(files, proceed);
  } catch (...) {
    if (!existed) fs::remove_all(dir, ec);
    throw;
  }
  for (const auto& name : stale)
    if (std::none_of(named.begin(), named.end(), [&](const auto& f) { return f.first == name; })) fs::remove(dir / name, ec);
}

void write_file_atomic(const std::filesystem::path& path, std::string_view text) {
  write_files_atomic({{path, std::string(text)}});
}

}  // namespace hddcal
