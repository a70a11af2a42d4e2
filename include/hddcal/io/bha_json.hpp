// The BHA geometry file (`hddcal.bha.v1`, docs/model.md, "The drill string's interference").
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "hddcal/core/bha.hpp"

namespace hddcal {

/// Parses `{"format": "hddcal.bha.v1", "mag_positions_m": {"mag1": 0.5, ...},
/// "steel_ahead_m": 2.0, "steel_behind_m": -2.5}` (either steel end may be left out). Throws
/// InputError naming `source` and what is wrong (a missing key, a value not a number, a
/// geometry BhaGeometry::validate refuses).
BhaGeometry parse_bha(std::string_view text, const std::string& source);
BhaGeometry read_bha(const std::filesystem::path& path);
/// The geometry as parse_bha reads it (every number at full precision).
std::string bha_to_json(const BhaGeometry& geometry);

}  // namespace hddcal
