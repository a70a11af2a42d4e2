// --site LAT,LON,HEIGHT_M and --date YYYY-MM-DD: a reference from the World Magnetic Model,
// for `reference` and wherever a reference is taken (survey, track, path).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/navigation/survey/geomagnetic_model.hpp"

namespace hddcal::cli {

struct SiteArgs {
  std::vector<double> site;  ///< latitude, longitude (deg), height above the ellipsoid (m)
  std::string date;
  bool extrapolate = false;
  bool given() const { return !site.empty(); }
};

/// Registers --site, --date and --extrapolate; `required` for `reference` itself.
void add_site_options(CLI::App& app, SiteArgs& args, bool required);

struct SiteAt {
  GeodeticSite site;
  double decimal_year = 0.0;
};
/// The site and the decimal year of the arguments: ArgumentError for a site off the Earth
/// (exit 64); InputError for a date outside the model's validity without --extrapolate
/// (exit 2, formats.md).
SiteAt site_at(const SiteArgs& args);

/// The reference of the arguments (site_reference of the WMM2025).
SiteReference site_reference_of(const SiteArgs& args);
/// The site's reference of a command that needs one: `--reference REFERENCE.json` (`reference`)
/// or `--site`/`--date`, exactly one (ArgumentError otherwise).
SiteReference required_site_reference(const std::string& reference, const SiteArgs& args);

/// A reference field as a command took it: total field and dip, with the σ a REFERENCE.json
/// or the model gives (unset for plain numbers).
struct TakenReference {
  std::optional<double> field_nT, dip_deg;
  std::optional<double> field_sigma_nT, dip_sigma_deg, declination_sigma_deg;
  std::optional<double> declination_deg;  ///< a site's or a REFERENCE.json's (not TOTAL,DIP)
};
/// `--reference` as TOTAL_nT,DIP_deg or a REFERENCE.json path, or --site/--date (one of them;
/// ArgumentError for both); none when neither is given. A total field in µT is refused.
TakenReference take_reference(const std::string& reference, const SiteArgs& site);

}  // namespace hddcal::cli
