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

}  // namespace hddcal
