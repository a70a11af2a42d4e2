// Readers of the bore-path inputs (formats.md, "Bore path"): an error model in the OWSG table
// layout, its header, the site's reference data, and the survey stations.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/error_model.hpp"

namespace hddcal {

/// An OWSG-style model table (`tests/data/iscwsa/*.model.csv`): columns `Code`, `Magnitude`,
/// `Units`, `Prop.`, `Depth Formula`, `Inclination Formula`, `Azimuth Formula` (required),
/// `Term Description`, `Wt.Fn.` and the three `Singularity … Formula` columns (optional).
/// Every magnitude is converted to SI by its unit (m, ft, 1/m, 1/ft, deg, rad, deg.nT, nT,
/// m/s2, mg, -); every formula is compiled, so a wrong name is refused at its cell.
///
/// With `errata`, the published ISCWSA MWD Rev5 table's two known propagation errata are
/// corrected (and said in the term's `erratum`): its XYM2 row prints R and its XYM4E row S,
/// where the Rev5 workbook's own diagnostic data treat XYM2 as systematic (as Rev4 prints it)
/// and XYM4E as random (as XYM3E). Only rows printed so, in a table with the Rev5 XYM3E and
/// XYM4E terms (SPE 90408 Alt. 3), are touched.
ErrorModel parse_error_model(std::string_view text, const std::string& source, bool errata = true);
ErrorModel read_error_model(const std::filesystem::path& path, bool errata = true);

/// The model as an OWSG table (the layout parse_error_model reads): every term's code, text,
/// magnitude as given with its unit, propagation with its P1–P3 flags (R 0,0,0; S 1,0,0;
/// W 1,1,0; G 1,1,1) and formulas, each cell quoted where it needs it. Throws ArgumentError for
/// a magnitude that is not finite.
std::string error_model_to_csv(const ErrorModel& model);

/// The ISCWSA MWD Rev5 model (the OWSG table of tests/data/iscwsa, compiled in), with its
/// header and its errata corrected: the default base of a unit's own tool model.
ErrorModel builtin_rev5_model();

/// The model's header (`*.model-info.json`): its name, "Revision No", "Default Tortusity (rad/m)"
/// (the workbooks' spelling; "Tortuosity" is accepted too).
ErrorModelInfo parse_error_model_info(std::string_view text, const std::string& source);
ErrorModelInfo read_error_model_info(const std::filesystem::path& path);

/// The site's reference data (`*.reference.json`: an object, or one under "reference"):
/// "G (m/s2)", "Btotal (nT)", "Dip (deg)", "Declination (deg)" required; "Latitude (deg)",
/// "Convergence (deg)", "Azimuth Ref" (TRUE or GRID), "Depth Units" (m or ft),
/// "Vertical Inc Limit (deg)", "Feet to metres conversion" optional.
/// Also the model's 1σ where given ("Btotal sigma (nT)", "Dip sigma (deg)", "Declination sigma
/// (deg)": `hddcal reference` writes them).
SiteReference parse_site_reference(std::string_view text, const std::string& source);
SiteReference read_site_reference(const std::filesystem::path& path);

/// Where a reference came from: the model, the site and the date (`hddcal reference`).
struct ReferenceProvenance {
  std::string model;        ///< "WMM-2025"
  std::string date;         ///< YYYY-MM-DD
  double decimal_year = 0.0;
  double longitude_deg = 0.0, height_m = 0.0;
};
/// The reference as REFERENCE.json (the layout parse_site_reference reads, the ISCWSA example's keys),
/// with its 1σ and the provenance.
std::string site_reference_to_json(const SiteReference& reference, const ReferenceProvenance& provenance);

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
