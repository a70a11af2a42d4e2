#include "site_option.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "format.hpp"
#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/io/plausibility.hpp"

namespace hddcal::cli {

void add_site_options(CLI::App& app, SiteArgs& a, bool required) {
  const char* g = "Reference from the World Magnetic Model 2025";
  auto* site = app.add_option("--site", a.site, "LAT,LON,HEIGHT_M: WGS84 geodetic latitude and longitude (deg, east +), "
                                                "height above the ellipsoid (m)")
                   ->delimiter(',')
                   ->expected(3)
                   ->group(g);
  auto* date = app.add_option("--date", a.date, "YYYY-MM-DD: the survey's date")->check(iso_date())->group(g);
  app.add_flag("--extrapolate", a.extrapolate, "take a date outside the model's validity (2025–2030)")->group(g);
  if (required) {
    site->required();
    date->required();
  } else {
    site->needs(date);
    date->needs(site);
  }
}

SiteAt site_at(const SiteArgs& a) {
  SiteAt at;
  at.site = GeodeticSite{a.site.at(0), a.site.at(1), a.site.at(2)};
  try {
    at.site.validate();
  } catch (const ArgumentError& e) {
    throw ArgumentError(fmt::format("--site: {}", e.what()));
  }
  try {
    at.decimal_year = parse_iso_date(a.date).decimal_year();
  } catch (const ArgumentError& e) {
    throw ArgumentError(fmt::format("--date: {}", e.what()));
  }
  const GeomagneticModel& model = GeomagneticModel::wmm2025();
  if (!a.extrapolate && (at.decimal_year < model.valid_from() || at.decimal_year > model.valid_to()))
    throw InputError("--date", 0, 0,
                     fmt::format("{} lies outside {}'s validity ({:g}–{:g}); --extrapolate to use it anyway", a.date,
                                 model.name(), model.valid_from(), model.valid_to()));
  return at;
}

SiteReference site_reference_of(const SiteArgs& a) {
  const SiteAt at = site_at(a);
  return site_reference(GeomagneticModel::wmm2025(), at.site, at.decimal_year, a.extrapolate);
}

SiteReference required_site_reference(const std::string& reference, const SiteArgs& a) {
  if (reference.empty() == !a.given())
    throw ArgumentError("give the site's reference: --reference REFERENCE.json, or --site and --date");
  return a.given() ? site_reference_of(a) : read_site_reference(reference);
}

namespace {

/// TOTAL_nT,DIP_deg of --reference; unset when the text is not two numbers (a file's name).
std::optional<std::pair<double, double>> two_numbers(const std::string& text) {
  const auto comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos) return std::nullopt;
  double total = 0, dip = 0;
  if (!CLI::detail::lexical_cast(text.substr(0, comma), total) || !CLI::detail::lexical_cast(text.substr(comma + 1), dip))
    return std::nullopt;
  return std::pair{total, dip};
}

}  // namespace

TakenReference take_reference(const std::string& reference, const SiteArgs& site_args) {
  if (site_args.given() && !reference.empty()) throw ArgumentError("--reference and --site: give one reference");
  TakenReference t;
  std::optional<SiteReference> site;
  if (site_args.given()) site = site_reference_of(site_args);
  if (const auto v = two_numbers(reference)) {
    if (std::abs(v->first) <= 90 && v->second >= 5000)
      throw ArgumentError(fmt::format("--reference {:g},{:g}: the total field and the dip look swapped (TOTAL_nT,DIP_deg)",
                                      v->first, v->second));
    check_reference_field(v->first, "--reference: the total field");
    check_reference_dip(v->second, v->first, "--reference: the dip");
    t.field_nT = v->first;
    t.dip_deg = v->second;
  } else if (!reference.empty()) {
    site = read_site_reference(reference);
  }
  if (site) {
    t.field_nT = site->field_nT;
    t.dip_deg = rad2deg(site->dip_rad);
    if (site->field_sigma_nT) t.field_sigma_nT = *site->field_sigma_nT;
    if (site->dip_sigma_rad) t.dip_sigma_deg = rad2deg(*site->dip_sigma_rad);
    if (site->declination_sigma_rad) t.declination_sigma_deg = rad2deg(*site->declination_sigma_rad);
    t.declination_deg = rad2deg(site->declination_rad);
  }
  return t;
}

}  // namespace hddcal::cli
