#include "hddcal/io/job_spec.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "io/csv.hpp"
#include "io/json_fields.hpp"
#include "io/json_input.hpp"

namespace hddcal {
namespace {

/// A job file lists files and a few hundred coils; beyond this it is not one.
constexpr std::uintmax_t kMaxJobBytes = std::uintmax_t{16} << 20;
constexpr const char* kFormat = "hddcal.job.v1";
/// Positions in the path frame: a crossing is at most kMaxMd_m long (m).
constexpr double kMaxPosition_m = csv::kMaxMd_m;
constexpr double kMaxMoment_Am2 = 1e6;

bool is_mode(const std::string& m) { return m == "auto" || m == "dual" || m == "msa" || m == "off"; }

/// Reads the keys of one job, each error naming its key.
struct JobReader {
  detail::JsonFields in;
  std::filesystem::path folder;

  /// A file key: a non-empty string (a path relative to the job's folder), null, or absent.
  std::filesystem::path file(const nlohmann::json& j, const char* key, bool required = false) const {
    const nlohmann::json* v = detail::JsonFields::find(j, key);
    if (!v || v->is_null()) {
      if (required) throw in.error(key, "missing (a file relative to the job's folder)");
      return {};
    }
    const std::string text = in.file_name(*v, key);
    if (text.empty()) throw in.error(key, "an empty file name (null for none)");
    const std::filesystem::path p(text);
    return p.is_absolute() ? p : folder / p;
  }
  JobReferenceShots shots(const nlohmann::json& s) const {
    if (!s.is_object()) throw in.error("reference_shots", "expected an object");
    in.only_keys(s, "reference_shots", {"shots", "line_azimuth_deg", "line_azimuth_sigma_deg"});
    JobReferenceShots out;
    out.shots = file(s, "shots", true);
    out.line_azimuth_deg = in.number_in(in.member(s, "reference_shots", "line_azimuth_deg"), "reference_shots.line_azimuth_deg",
                                        0, 360, "°");
    out.line_azimuth_sigma_deg =
        in.optional_number_in(s, "reference_shots", "line_azimuth_sigma_deg", 0, 10, "°", 0.05).value();
    return out;
  }
  JobAsBuilt as_built(const nlohmann::json& a) const {
    if (!a.is_object()) throw in.error("as_built", "expected an object");
    in.only_keys(a, "as_built", {"crs", "entry", "formats"});
    JobAsBuilt out;
    out.crs = in.text(in.member(a, "as_built", "crs"), "as_built.crs");
    if (out.crs.empty()) throw in.error("as_built.crs", "an empty CRS (EPSG:CODE)");
    if (const auto* e = detail::JsonFields::find(a, "entry"); e && !e->is_null()) {
      if (!e->is_object()) throw in.error("as_built.entry", "expected an object (easting, northing, elevation_m)");
      in.only_keys(*e, "as_built.entry", {"easting", "northing", "elevation_m"});
      out.entry = Eigen::Vector3d(in.number_in(in.member(*e, "as_built.entry", "easting"), "as_built.entry.easting", -1e8, 1e8, ""),
                                  in.number_in(in.member(*e, "as_built.entry", "northing"), "as_built.entry.northing", -1e8, 1e8, ""),
                                  in.number_in(in.member(*e, "as_built.entry", "elevation_m"), "as_built.entry.elevation_m",
                                               -1e4, 1e4, "m"));
    }
    if (const auto* f = detail::JsonFields::find(a, "formats"); f && !f->is_null()) {
      if (!f->is_array() || f->empty()) throw in.error("as_built.formats", "expected a list of formats");
      out.formats.clear();
      for (std::size_t i = 0; i < f->size(); ++i) {
        const std::string key = fmt::format("as_built.formats[{}]", i);
        const std::string name = in.text((*f)[i], key.c_str());
        if (name != "csv" && name != "geojson" && name != "kml" && name != "dxf" && name != "landxml")
          throw in.error(key.c_str(), fmt::format("'{}' is none of csv, geojson, kml, dxf, landxml", csv::excerpt(name)));
        out.formats.push_back(name);
      }
    }
    return out;
  }
  JobUtility utility(const nlohmann::json& u, const std::string& key) const {
    if (!u.is_object()) throw in.error(key, "expected an object (name, line, sigma_m)");
    in.only_keys(u, key, {"name", "line", "sigma_m"});
    JobUtility out;
    out.name = in.text(in.member(u, key, "name"), key + ".name");
    if (out.name.empty()) throw in.error(key + ".name", "an empty name");
    const std::string file = in.file_name(in.member(u, key, "line"), key + ".line");
    if (file.empty()) throw in.error(key + ".line", "an empty file name");
    const std::filesystem::path p(file);
    out.line = p.is_absolute() ? p : folder / p;
    out.sigma_m = in.optional_number_in(u, key, "sigma_m", 1e-4, 100, "m", std::nullopt);
    return out;
  }
  JobSite site(const nlohmann::json& s) const {
    if (!s.is_object()) throw in.error("site", "expected an object");
    in.only_keys(s, "site", {"latitude_deg", "longitude_deg", "height_m", "date"});
    JobSite out;
    out.latitude_deg = in.number_in(in.member(s, "site", "latitude_deg"), "site.latitude_deg", -90, 90, "°");
    out.longitude_deg = in.number_in(in.member(s, "site", "longitude_deg"), "site.longitude_deg", -360, 360, "°");
    out.height_m = in.optional_number_in(s, "site", "height_m", -11e3, 1e6, "m", 0.0).value();
    out.date = in.text(in.member(s, "site", "date"), "site.date");
    try {
      (void)parse_iso_date(out.date);
    } catch (const ArgumentError& e) {
      throw in.error("site.date", e.what());
    }
    return out;
  }
  TieOn tie_on(const nlohmann::json& t) const {
    if (!t.is_object()) throw in.error("tie_on", "expected an object");
    in.only_keys(t, "tie_on", {"md_m", "inclination_deg", "azimuth_deg", "north_m", "east_m", "tvd_m"});
    TieOn out;
    const auto number = [&](const char* key, double lo, double hi, const char* unit) {
      return in.number_in(in.member(t, "tie_on", key), std::string("tie_on.") + key, lo, hi, unit);
    };
    out.station.md_m = number("md_m", 0, csv::kMaxMd_m, "m");
    out.station.inclination_rad = deg2rad(number("inclination_deg", 0, 180, "°"));
    out.station.azimuth_rad = wrap_2pi(deg2rad(number("azimuth_deg", -360, 360, "°")));
    out.station.md_text = fmt::format("{}", out.station.md_m);
    out.position_N = {number("north_m", -kMaxPosition_m, kMaxPosition_m, "m"),
                      number("east_m", -kMaxPosition_m, kMaxPosition_m, "m"),
                      number("tvd_m", -kMaxPosition_m, kMaxPosition_m, "m")};
    return out;
  }
  JobCoil coil(const nlohmann::json& c, const std::string& at) const {
    if (!c.is_object()) throw in.error(at, "expected an object");
    in.only_keys(c, at, {"log", "md_m", "position_m", "position_sigma_m", "coil_frequency_hz", "moment_Am2"});
    JobCoil out;
    const nlohmann::json* log = detail::JsonFields::find(c, "log");
    if (!log || !log->is_string() || log->get<std::string>().empty())
      throw in.error(at + ".log", "expected the coil's tracking log (a file relative to the job's folder)");
    out.log = folder / std::filesystem::path(in.file_name(*log, at + ".log"));
    out.md_m = in.number_in(in.member(c, at, "md_m"), at + ".md_m", 0, csv::kMaxMd_m, "m");
    out.position_N = in.vector<3>(in.member(c, at, "position_m"), at + ".position_m");
    if (!(out.position_N.cwiseAbs().maxCoeff() <= kMaxPosition_m))
      throw in.error(at + ".position_m", fmt::format("beyond {:g} km of the tie-on", kMaxPosition_m / 1e3));
    out.position_sigma_m = in.optional_number_in(c, at, "position_sigma_m", 0, 1e3, "m", 0.0).value();
    out.frequency_hz = in.optional_number_in(c, at, "coil_frequency_hz", 0.01, 1000, "Hz");
    out.moment_N = in.vector<3>(in.member(c, at, "moment_Am2"), at + ".moment_Am2");
    const double m = out.moment_N.norm();
    if (!(m > 0 && m <= kMaxMoment_Am2))
      throw in.error(at + ".moment_Am2", fmt::format("|m| {:g} A·m² lies outside (0, {:g}]", m, kMaxMoment_Am2));
    return out;
  }
};

}  // namespace

void JobSpec::validate() const {
  if (procedure.empty() == calibration.empty())
    throw ArgumentError("job: give the unit's calibration procedure or a calibration, one of the two");
  if (site.has_value() == !reference.empty())
    throw ArgumentError("job: give the site and date or a reference, one of the two");
  if (!is_mode(interference))
    throw ArgumentError(fmt::format("job: interference '{}' is none of auto, dual, msa, off", interference));
  if (stations.empty()) throw ArgumentError("job: no stations");
  if (!tie_on.position_N.allFinite() || !std::isfinite(tie_on.station.md_m) || tie_on.station.md_m < 0 ||
      !(tie_on.station.inclination_rad >= 0 && tie_on.station.inclination_rad <= kPi) ||
      !std::isfinite(tie_on.station.azimuth_rad))
    throw ArgumentError("job: a tie-on not finite, an md below 0 or an inclination outside 0…180°");
  for (const auto& c : coils) {
    if (c.log.empty()) throw ArgumentError("job: a coil without its tracking log");
    if (!(c.md_m >= 0 && c.md_m <= csv::kMaxMd_m) || !c.position_N.allFinite() || !(c.position_sigma_m >= 0))
      throw ArgumentError("job: a coil's md, position or σ out of range");
    if (!(c.moment_N.norm() > 0 && c.moment_N.norm() <= kMaxMoment_Am2))
      throw ArgumentError("job: a coil's moment of zero or beyond 10⁶ A·m²");
  }
  if (as_built) {
    if (as_built->crs.empty()) throw ArgumentError("job: as_built: a CRS (EPSG:CODE)");
    if (!as_built->entry && !site)
      throw ArgumentError("job: as_built: the entry on the grid (as_built.entry), where the job has no site");
    if (as_built->entry && !as_built->entry->allFinite()) throw ArgumentError("job: as_built: an entry not finite");
    if (as_built->formats.empty()) throw ArgumentError("job: as_built: no format");
  }
}

JobSpec parse_job_spec(std::string_view text, const std::string& source, const std::filesystem::path& folder) {
  const nlohmann::json j = detail::parse_json(text, source);
  if (!j.is_object()) throw InputError(source, 1, 1, fmt::format("expected a JSON object ({})", kFormat));
  if (!j.contains("format") || j["format"] != kFormat)
    throw InputError(source, 0, 0, fmt::format("'format' must be \"{}\"", kFormat));
  const JobReader r{detail::JsonFields(source), folder};
  // Every key known: a misspelt one ("coil", "position_sigma", "BHA") would silently be a job
  // without it.
  r.in.only_keys(j, "", {"format", "name", "procedure", "calibration", "thermal", "site", "reference", "reference_shots", "base_station", "start_utc", "bha",
                         "interference", "stations", "tie_on", "model", "plan", "coils", "as_built", "utilities"});
  JobSpec job;
  job.source = source;
  if (const auto* n = detail::JsonFields::find(j, "name"); n && !n->is_null()) job.name = r.in.text(*n, "name");
  job.procedure = r.file(j, "procedure");
  job.calibration = r.file(j, "calibration");
  job.thermal = r.file(j, "thermal");
  if (const auto* s = detail::JsonFields::find(j, "site"); s && !s->is_null()) job.site = r.site(*s);
  job.reference = r.file(j, "reference");
  if (const auto* s = detail::JsonFields::find(j, "reference_shots"); s && !s->is_null()) job.reference_shots = r.shots(*s);
  if (const auto* t = detail::JsonFields::find(j, "start_utc"); t && !t->is_null()) {
    try {
      job.start_utc_s = parse_iso_utc(r.in.text(*t, "start_utc"));
    } catch (const ArgumentError& e) {
      throw r.in.error("start_utc", e.what());
    }
  }
  if (const auto* b = detail::JsonFields::find(j, "base_station"); b && !b->is_null()) {
    if (b->is_array()) {
      for (std::size_t i = 0; i < b->size(); ++i) {
        const std::string key = fmt::format("base_station[{}]", i);
        const std::filesystem::path p(r.in.file_name((*b)[i], key.c_str()));
        job.base_station.push_back(p.is_absolute() ? p : folder / p);
      }
    } else {
      job.base_station.push_back(r.file(j, "base_station"));
    }
  }
  job.bha = r.file(j, "bha");
  if (const auto* m = detail::JsonFields::find(j, "interference"); m && !m->is_null()) {
    job.interference = r.in.text(*m, "interference");
    if (!is_mode(job.interference))
      throw r.in.error("interference", fmt::format("'{}' is none of auto, dual, msa, off", csv::excerpt(job.interference)));
  }
  job.stations = r.file(j, "stations", true);
  job.tie_on = r.tie_on(r.in.member(j, "", "tie_on"));
  job.model = r.file(j, "model");
  job.plan = r.file(j, "plan");
  if (const auto* a = detail::JsonFields::find(j, "as_built"); a && !a->is_null()) job.as_built = r.as_built(*a);
  if (const auto* u = detail::JsonFields::find(j, "utilities"); u && !u->is_null()) {
    if (!u->is_array()) throw r.in.error("utilities", "expected an array of utilities");
    for (std::size_t i = 0; i < u->size(); ++i) job.utilities.push_back(r.utility((*u)[i], fmt::format("utilities[{}]", i)));
  }
  if (const auto* c = detail::JsonFields::find(j, "coils"); c && !c->is_null()) {
    if (!c->is_array()) throw r.in.error("coils", "expected an array of coils");
    for (std::size_t i = 0; i < c->size(); ++i) job.coils.push_back(r.coil((*c)[i], fmt::format("coils[{}]", i)));
  }
  try {
    job.validate();
  } catch (const ArgumentError& e) {
    throw InputError(source, 0, 0, e.what());
  }
  return job;
}

JobSpec read_job_spec(const std::filesystem::path& path) {
  return parse_job_spec(csv::read_text(path, kMaxJobBytes), path.string(), path.parent_path());
}

std::string job_spec_to_json(const JobSpec& job, const std::filesystem::path& folder) {
  job.validate();
  const auto file = [&](const std::filesystem::path& p) -> nlohmann::ordered_json {
    if (p.empty()) return nullptr;
    const std::filesystem::path rel = p.lexically_relative(folder);
    return (rel.empty() || *rel.begin() == "..") ? p.generic_string() : rel.generic_string();
  };
  const auto vec = [](const Eigen::Vector3d& v) { return nlohmann::ordered_json{v[0], v[1], v[2]}; };
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["name"] = job.name;
  j["procedure"] = file(job.procedure);
  j["calibration"] = file(job.calibration);
  j["thermal"] = file(job.thermal);
  if (job.site)
    j["site"] = {{"latitude_deg", job.site->latitude_deg}, {"longitude_deg", job.site->longitude_deg},
                 {"height_m", job.site->height_m}, {"date", job.site->date}};
  else
    j["site"] = nullptr;
  j["reference"] = file(job.reference);
  if (job.reference_shots)
    j["reference_shots"] = {{"shots", file(job.reference_shots->shots)},
                            {"line_azimuth_deg", job.reference_shots->line_azimuth_deg},
                            {"line_azimuth_sigma_deg", job.reference_shots->line_azimuth_sigma_deg}};
  if (job.start_utc_s) j["start_utc"] = format_iso_utc(*job.start_utc_s);
  if (job.base_station.size() == 1) j["base_station"] = file(job.base_station.front());
  else if (!job.base_station.empty()) {
    j["base_station"] = nlohmann::ordered_json::array();
    for (const auto& b : job.base_station) j["base_station"].push_back(file(b));
  }
  j["bha"] = file(job.bha);
  j["interference"] = job.interference;
  j["stations"] = file(job.stations);
  const TieOn& t = job.tie_on;
  j["tie_on"] = {{"md_m", t.station.md_m}, {"inclination_deg", rad2deg(t.station.inclination_rad)},
                 {"azimuth_deg", rad2deg(t.station.azimuth_rad)}, {"north_m", t.position_N[0]},
                 {"east_m", t.position_N[1]}, {"tvd_m", t.position_N[2]}};
  j["model"] = file(job.model);
  j["plan"] = file(job.plan);
  nlohmann::ordered_json coils = nlohmann::ordered_json::array();
  for (const auto& c : job.coils) {
    nlohmann::ordered_json x = {{"log", file(c.log)}, {"md_m", c.md_m}, {"position_m", vec(c.position_N)},
                                {"position_sigma_m", c.position_sigma_m}, {"moment_Am2", vec(c.moment_N)}};
    if (c.frequency_hz) x["coil_frequency_hz"] = *c.frequency_hz;
    coils.push_back(x);
  }
  j["coils"] = coils;
  if (!job.utilities.empty()) {
    nlohmann::ordered_json u = nlohmann::ordered_json::array();
    for (const auto& x : job.utilities) {
      nlohmann::ordered_json e = {{"name", x.name}, {"line", file(x.line)}};
      if (x.sigma_m) e["sigma_m"] = *x.sigma_m;
      u.push_back(e);
    }
    j["utilities"] = u;
  }
  if (job.as_built) {
    nlohmann::ordered_json a = {{"crs", job.as_built->crs}, {"formats", job.as_built->formats}};
    if (job.as_built->entry)
      a["entry"] = {{"easting", (*job.as_built->entry)[0]}, {"northing", (*job.as_built->entry)[1]},
                    {"elevation_m", (*job.as_built->entry)[2]}};
    j["as_built"] = a;
  }
  return j.dump(2) + "\n";
}

}  // namespace hddcal
