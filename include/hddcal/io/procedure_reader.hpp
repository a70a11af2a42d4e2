// Procedure recordings (formats.md, "Procedure recording"): the reader. Throws InputError naming
// the file, the line and the column of the first problem; never modifies its input.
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

/// Parses a procedure recording (formats.md) from text; `source` names it in errors.
Recording parse_procedure(std::string_view text, const std::string& source,
                          const ReadOptions& options = {});
/// A procedure file's bytes as read_procedure reads them (its size and line limits, the stop
/// flag): to parse and to fingerprint (the records' SHA-256) one and the same read.
std::string read_procedure_text(const std::filesystem::path& path, const ReadOptions& options = {});
/// Reads a procedure recording from a file.
Recording read_procedure(const std::filesystem::path& path, const ReadOptions& options = {});

}  // namespace hddcal
