// The ISCWSA error model's format: the OWSG model table (its reader and its writer) and the
// model's header. The site's reference is in site_reference_json.hpp, the stations in
// bore_stations_csv.hpp.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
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

/// A tool model shipped with the project (docs/anticollision.md, "Tool models by name"): the
/// ISCWSA MWD Rev5 model (`ISCWSA-MWD-Rev5`, also `MWD`) and the fixed-rig MWD sheets of the
/// OWSG "Set A" tool models, Rev 5.1 (`MWD+SRGM`, `MWD+IFR1`, `MWD+IFR2+SAG+MS`, …) as
/// published, each read by parse_error_model from the sheet as it is.
struct BuiltinModelEntry {
  std::string name;         ///< what `--model NAME` takes (case-insensitive)
  std::string long_name;    ///< "OWSG MWD + IFR1"
  std::string prefix;       ///< the OWSG prefix ("A005Mc"), empty for the ISCWSA model
  std::string application;  ///< what the model is for, as the sheet says
  std::optional<double> revision;
  std::size_t terms = 0;
};
std::vector<BuiltinModelEntry> builtin_error_models();
/// The shipped model `name` (case-insensitive). Throws ArgumentError for another name, with
/// the nearest shipped one and the list.
ErrorModel builtin_error_model(std::string_view name);

/// A model by file or by name (`--model`, JOB.json's `model`): the file `path` where it exists
/// or ends in `.csv`, else the shipped model named as its file name (builtin_error_model).
ErrorModel load_error_model(const std::filesystem::path& path, bool errata = true);

/// The model's header (`*.model-info.json`): its name, "Revision No", "Default Tortusity (rad/m)"
/// (the workbooks' spelling; "Tortuosity" is accepted too).
ErrorModelInfo parse_error_model_info(std::string_view text, const std::string& source);
ErrorModelInfo read_error_model_info(const std::filesystem::path& path);

}  // namespace hddcal
