#include "hddcal/io/bha_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "hddcal/core/errors.hpp"
#include "io/csv.hpp"
#include "io/json_fields.hpp"
#include "io/json_input.hpp"

namespace hddcal {
namespace {

/// A BHA file is a few lines; anything beyond this is not one.
constexpr std::uintmax_t kMaxBhaBytes = std::uintmax_t{1} << 20;
constexpr const char* kFormat = "hddcal.bha.v1";

}  // namespace

BhaGeometry parse_bha(std::string_view text, const std::string& source) {
  const nlohmann::json j = detail::parse_json(text, source);
  if (!j.is_object()) throw InputError(source, 1, 1, "expected a JSON object (hddcal.bha.v1)");
  if (!j.contains("format") || j["format"] != kFormat)
    throw InputError(source, 0, 0, fmt::format("'format' must be \"{}\"", kFormat));
  const detail::JsonFields in(source);
  // positions along the housing (m); their range is the geometry's own check (validate)
  const auto number = [&](const nlohmann::json& v, const std::string& key) { return in.number(v, key); };
  BhaGeometry g;
  if (!j.contains("mag_positions_m") || !j["mag_positions_m"].is_object() || j["mag_positions_m"].empty())
    throw InputError(source, 0, 0, "'mag_positions_m' must be an object of magnetometer name → position (m)");
  for (const auto& [name, v] : j["mag_positions_m"].items()) {
    if (name.empty() || name.size() > 64 ||
        name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos)
      throw InputError(source, 0, 0, fmt::format("'mag_positions_m': '{}' is not a triad name", csv::excerpt(name)));
    g.magnetometers.push_back(name);
    g.positions_m.push_back(number(v, "mag_positions_m." + name));
  }
  if (j.contains("steel_ahead_m")) g.steel_ahead_m = number(j["steel_ahead_m"], "steel_ahead_m");
  if (j.contains("steel_behind_m")) g.steel_behind_m = number(j["steel_behind_m"], "steel_behind_m");
  try {
    g.validate();
  } catch (const ArgumentError& e) {
    throw InputError(source, 0, 0, e.what());
  }
  return g;
}

BhaGeometry read_bha(const std::filesystem::path& path) {
  return parse_bha(csv::read_text(path, kMaxBhaBytes), path.string());
}

std::string bha_to_json(const BhaGeometry& g) {
  g.validate();
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  nlohmann::ordered_json mags = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < g.magnetometers.size(); ++k) mags[g.magnetometers[k]] = g.positions_m[k];
  j["mag_positions_m"] = mags;
  if (g.steel_ahead_m) j["steel_ahead_m"] = *g.steel_ahead_m;
  if (g.steel_behind_m) j["steel_behind_m"] = *g.steel_behind_m;
  return j.dump(2) + "\n";
}

}  // namespace hddcal
