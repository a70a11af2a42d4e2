// Survey stations as the bore path reads them (the ISCWSA layout or a survey result), and the
// tie-on given in the same terms.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/error_model.hpp"

namespace hddcal {

/// Survey stations: `md`, `inclination_deg`, `azimuth_true_deg` (md in the reference's depth
/// units; the azimuth grid when the reference says GRID), or a survey result of `survey`
/// with `md_m`, `inclination_deg` and the magnetic `azimuth_deg` (turned to true with the
/// reference's declination). The depth must increase strictly and stay within ±100 km, no
/// course may turn the bore round (180°), at least two stations; files up to 16 MiB.
/// A survey result with a `pitch_deg` column must have inclination_deg = 90° + pitch_deg (the
/// drilling inclination, formats.md): one written as 90° − pitch by an earlier version turns
/// the bore upside down and is refused at its cell.
///
/// How the file's md and azimuth read, for a tie-on given in the same terms (tie_on_from).
struct StationUnits {
  double depth_to_m = 1.0;        ///< md × this = metres
  double azimuth_turn_rad = 0.0;  ///< azimuth + this = true azimuth
  /// A survey result's rows that failed their checks (a non-empty `failed_checks`): left out of
  /// the stations, each as "md M (its checks)", for the caller to say so.
  std::vector<std::string> left_out{};
};
std::vector<BoreStation> parse_bore_stations(std::string_view text, const std::string& source,
                                             const SiteReference& reference, StationUnits* units = nullptr);
std::vector<BoreStation> read_bore_stations(const std::filesystem::path& path, const SiteReference& reference,
                                            StationUnits* units = nullptr);

/// A tie-on from `MD,INC,AZ,NORTH,EAST,TVD` (six numbers): md, inclination and azimuth read
/// as a row of the stations file reads (`units`: its md units, its azimuth reference; deg),
/// north, east and TVD in metres. Throws ArgumentError (naming `what`) for another count, a
/// number that is not finite, an inclination outside [0, 180)°, an azimuth outside 0…360°, a
/// negative md or one beyond 100 km, a position beyond 100 km, a TVD beyond ±20 km.
TieOn tie_on_from(const std::vector<double>& values, const StationUnits& units, const std::string& what);

}  // namespace hddcal
