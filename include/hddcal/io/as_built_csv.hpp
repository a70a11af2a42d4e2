// AS_BUILT.csv (docs/anticollision.md): an as-built line's points, `north_m`, `east_m`, `tvd_m`
// in the path frame (true north, east, TVD from the bore's tie-on's reference, m), and each
// point's 1σ: `sigma_m` (every axis), or `sigma_north_m`, `sigma_east_m`, `sigma_tvd_m`; without
// either the σ given to the reader. Its reader; InputError at the cell.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "hddcal/core/as_built_line.hpp"

namespace hddcal {

/// Reads an as-built line: two points or more, each within 100 km, no two consecutive the same,
/// each σ in (0, 100) m. `sigma_m` is the σ of a file without σ columns (none: InputError asking
/// for one).
AsBuiltLine parse_as_built(std::string_view text, const std::string& source, std::optional<double> sigma_m = {});
AsBuiltLine read_as_built(const std::filesystem::path& path, std::optional<double> sigma_m = {});

}  // namespace hddcal
