// Atomic output: see hddcal/io/atomic_output.hpp.
#include "hddcal/io/atomic_output.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>

#include "hddcal/core/errors.hpp"

namespace hddcal {

void write_files_atomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files) {
  namespace fs = std::filesystem;
  std::random_device rd;
  std::vector<fs::path> temps;
  auto discard = [&temps] {
    std::error_code ignored;
    for (const auto& t : temps) fs::remove(t, ignored);
  };
  // Every file to a temporary beside it first; only when all are written, rename them all.
  for (const auto& [path, text] : files) {
    const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
    const fs::path tmp = dir / fmt::format(".{}.{:08x}.tmp", path.filename().string(), rd());
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      const std::string why = std::strerror(errno);
      discard();
      throw InputError(path.string(), 0, 0, "cannot write: " + why);
    }
    temps.push_back(tmp);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      discard();
      throw InputError(path.string(), 0, 0, "cannot write: I/O error");
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code ec;
    fs::rename(temps[i], files[i].first, ec);
    if (ec) {
      temps.erase(temps.begin(), temps.begin() + static_cast<std::ptrdiff_t>(i));
      discard();
      throw InputError(files[i].first.string(), 0, 0, "cannot write: " + ec.message());
    }
  }
}

void write_file_atomic(const std::filesystem::path& path, std::string_view text) {
  write_files_atomic({{path, std::string(text)}});
}

}  // namespace hddcal
