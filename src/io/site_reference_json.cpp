// The site's reference data (REFERENCE.json): its reader and its writer.
#include "hddcal/io/site_reference_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "io/csv.hpp"
#include "io/json_fields.hpp"
#include "io/json_input.hpp"

namespace hddcal {

namespace {

/// A reference is a dozen keys; anything beyond this is not one.
constexpr std::uintmax_t kMaxReferenceBytes = std::uintmax_t{1} << 20;

}  // namespace

SiteReference parse_site_reference(std::string_view text, const std::string& source) {
  const nlohmann::json root = detail::parse_json(text, source);
  const nlohmann::json& j = root.is_object() && root.contains("reference") ? root["reference"] : root;
  if (!j.is_object()) throw InputError(source, 1, 1, "expected a JSON object of reference data");
  const detail::JsonFields in(source);
  const auto number = [&](const char* key, double lo, double hi, const char* unit) {
    return in.number_in(in.member(j, "", key), key, lo, hi, unit);
  };
  const auto optional = [&](const char* key, double lo, double hi, const char* unit, std::optional<double> fallback) {
    return in.optional_number_in(j, "", key, lo, hi, unit, fallback);
  };
  const auto word = [&](const char* key, const char* fallback) {
    const nlohmann::json* v = detail::JsonFields::find(j, key);
    return v ? csv::lower(in.text(*v, key)) : std::string(fallback);
  };
  SiteReference r;
  r.gravity_m_s2 = number("G (m/s2)", 9.7, 9.9, "m/s²");
  r.field_nT = number("Btotal (nT)", 10000, 100000, "nT");
  r.dip_rad = deg2rad(number("Dip (deg)", -89.9, 89.9, "°"));
  r.declination_rad = deg2rad(number("Declination (deg)", -180, 180, "°"));
  r.latitude_rad = deg2rad(*optional("Latitude (deg)", -90, 90, "°", 0.0));
  r.convergence_rad = deg2rad(*optional("Convergence (deg)", -180, 180, "°", 0.0));
  r.vertical_inc_limit_rad = deg2rad(*optional("Vertical Inc Limit (deg)", 1e-9, 5, "°", 0.0001));
  r.feet_to_m = *optional("Feet to metres conversion", 0.3, 0.31, "", 0.3048);
  const std::string ref = word("Azimuth Ref", "true");
  if (ref != "true" && ref != "grid") throw in.error("Azimuth Ref", "expected TRUE or GRID");
  r.grid_azimuth = ref == "grid";
  const std::string units = word("Depth Units", "m");
  if (units != "m" && units != "ft") throw in.error("Depth Units", "expected m or ft");
  r.feet = units == "ft";
  r.field_sigma_nT = optional("Btotal sigma (nT)", 0, 10000, "nT", std::nullopt);
  if (const auto s = optional("Dip sigma (deg)", 0, 90, "°", std::nullopt)) r.dip_sigma_rad = deg2rad(*s);
  if (const auto s = optional("Declination sigma (deg)", 0, 180, "°", std::nullopt)) r.declination_sigma_rad = deg2rad(*s);
  return r;
}

std::string site_reference_to_json(const SiteReference& r, const ReferenceProvenance& p) {
  nlohmann::ordered_json j;
  j["Latitude (deg)"] = rad2deg(r.latitude_rad);
  j["Longitude (deg)"] = p.longitude_deg;
  j["Height (m)"] = p.height_m;
  j["G (m/s2)"] = r.gravity_m_s2;
  j["Btotal (nT)"] = r.field_nT;
  j["Dip (deg)"] = rad2deg(r.dip_rad);
  j["Declination (deg)"] = rad2deg(r.declination_rad);
  j["Convergence (deg)"] = rad2deg(r.convergence_rad);
  j["Azimuth Ref"] = r.grid_azimuth ? "GRID" : "TRUE";
  j["Depth Units"] = r.feet ? "ft" : "m";
  if (r.field_sigma_nT) j["Btotal sigma (nT)"] = *r.field_sigma_nT;
  if (r.dip_sigma_rad) j["Dip sigma (deg)"] = rad2deg(*r.dip_sigma_rad);
  if (r.declination_sigma_rad) j["Declination sigma (deg)"] = rad2deg(*r.declination_sigma_rad);
  j["Model"] = p.model;
  j["Date"] = p.date;
  j["Decimal year"] = p.decimal_year;
  return j.dump(2) + "\n";
}

SiteReference read_site_reference(const std::filesystem::path& path) {
  return parse_site_reference(csv::read_text(path, kMaxReferenceBytes), path.string());
}

}  // namespace hddcal
