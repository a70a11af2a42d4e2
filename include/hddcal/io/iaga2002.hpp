// INTERMAGNET's IAGA-2002 exchange format (docs/site-field.md): a base station's record.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/base_station.hpp"

namespace hddcal {

/// An IAGA-2002 file (minute `.min` or second `.sec`): its header records (label from column 2,
/// value from column 25: Station Name, IAGA CODE, Geodetic Latitude/Longitude, Elevation,
/// Reported, Data Type), comment records (` #`, the baseline declination `# DECBAS` in tenths
/// of minutes of arc east), the column header `DATE TIME DOY ...` and the data rows. Elements
/// HDZF, HEZF, XYZF, DHZF and the like (any order of H with D or E, or X with Y, then Z, and F),
/// or F alone: H, E, X, Y, Z, F in nT, D in minutes of arc. 99999 (missing) and 88888 (not
/// recorded) are NaN. A variation file's H and D/E are turned to true north by its DECBAS
/// (without one, taken along true north: say so with `baseline_declination_rad` unset).
/// Throws InputError at the line and column: another orientation (UVW), an unknown element, a
/// time that does not increase or a step beyond 5 intervals (a gap), a row that is not one.
BaseStationRecord parse_iaga2002(std::string_view text, const std::string& source);
BaseStationRecord read_iaga2002(const std::filesystem::path& path);
/// Several files (several days) as one record: the same station and elements, in time order,
/// each beginning after the last ended; InputError naming the file otherwise.
BaseStationRecord read_iaga2002_files(const std::vector<std::filesystem::path>& paths);

/// The record as an IAGA-2002 file of its own (XYZF: true north, east, down and F, nT; its
/// station, code, place and data type in the header; a missing value 99999.00), to 0.01 nT: what
/// parse_iaga2002 reads back. For a simulated base station (simulation/storm_simulation.hpp).
/// Throws ArgumentError for a record without samples or with times that do not increase.
std::string iaga2002_text(const BaseStationRecord& record);

}  // namespace hddcal
