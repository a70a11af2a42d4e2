// Readers of the bore-path inputs: the OWSG model table, its header, the site reference and
// the survey stations (formats.md, "Bore path").
#include "hddcal/io/error_model_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/formula.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/csv_field.hpp"
#include "io/csv.hpp"
#include "io/json_input.hpp"

namespace hddcal {

namespace {

/// Size limit of the inputs here (bytes): a model table has tens of rows; a well has at most
/// tens of thousands of stations (16 MiB is ~500,000 ISCWSA rows, whose per-source
/// covariances take ~1.3 GB).
constexpr std::uintmax_t kMaxModelBytes = std::uintmax_t{16} << 20;
/// The largest measured depth taken (m): ten times the longest well drilled.
constexpr double kMaxDepthM = 100e3;
/// A TVD beyond 20 km above or below the reference is no bore's (m).
constexpr double kMaxTvdM = 20e3;
/// A course may not turn by more than this (rad): at 180° its arc is undefined.
constexpr double kMaxDoglegRad = kPi - 1e-6;
/// The sharpest bend a drill string takes: 30° per 30 m (short-radius drilling; HDD rods bend
/// a tenth of that). Below 3 m of course the limit stays at 3°, so that the noise of stations
/// close together is not taken for a bend.
constexpr double kMaxDoglegPer30mRad = 30.0 * kPi / 180.0;
constexpr double kMinCourseForDoglegM = 3.0;

/// The course from `p` to `s`: refused (at the inclination's cell) when it turns the bore round
/// (its arc undefined) or bends beyond kMaxDoglegPer30mRad.
void check_course(const BoreStation& p, const BoreStation& s, const std::string& source, std::size_t line,
                  std::size_t column) {
  const double c = std::sin(p.inclination_rad) * std::sin(s.inclination_rad) * std::cos(s.azimuth_rad - p.azimuth_rad) +
                   std::cos(p.inclination_rad) * std::cos(s.inclination_rad);
  const double dogleg = std::acos(std::clamp(c, -1.0, 1.0));
  if (dogleg > kMaxDoglegRad)
    throw InputError(source, line, column, "the course turns the bore round (a 180° dogleg): its arc is undefined");
  const double course_m = s.md_m - p.md_m;
  if (dogleg > kMaxDoglegPer30mRad * std::max(course_m, kMinCourseForDoglegM) / 30.0)
    throw InputError(source, line, column,
                     fmt::format("the course from md {} bends {:.1f}° in {:.3g} m ({:.0f}°/30 m): no drill string "
                                 "bends beyond {:.0f}°/30 m; a mistyped angle, or md in other units?",
                                 csv::excerpt(p.md_text), rad2deg(dogleg), course_m, rad2deg(dogleg) * 30.0 / course_m,
                                 rad2deg(kMaxDoglegPer30mRad)));
}

/// Stations whose every inclination is at most π and every azimuth at most 2π, some inclination
/// beyond 0.5 (28° in radians, a bore that leaves the vertical) and some course of 30 m: in
/// degrees that is a hole within 3° of the vertical heading only north (0–6.3°), in radians any
/// bore. Refused with the likely cause.
void check_not_radians(const std::vector<BoreStation>& st, const std::string& source, std::size_t line,
                       std::size_t column) {
  double max_inc = 0, max_az = 0;
  for (const auto& s : st) max_inc = std::max(max_inc, s.inclination_rad), max_az = std::max(max_az, s.azimuth_rad);
  // the values as written (deg) are 180/π times the radians read
  const double inc_written = rad2deg(max_inc), az_written = rad2deg(max_az);
  if (inc_written <= kPi && az_written <= 2 * kPi && inc_written > 0.5 && st.back().md_m - st.front().md_m >= 30.0)
    throw InputError(source, line, column,
                     fmt::format("every inclination is at most π ({:.3g}) and every azimuth at most 2π ({:.3g}): the "
                                 "angles look like radians; degrees expected",
                                 inc_written, az_written));
}
/// A survey result's inclination_deg and 90° + pitch_deg agree to its printed digits (deg).
constexpr double kInclinationPitchTolDeg = 0.01;

std::optional<Propagation> propagation_of(std::string p) {
  p = csv::lower(p);
  if (p == "r" || p == "random") return Propagation::Random;
  if (p == "s" || p == "systematic") return Propagation::Systematic;
  if (p == "w" || p == "well" || p == "per well") return Propagation::PerWell;
  if (p == "g" || p == "global") return Propagation::Global;
  return std::nullopt;
}

const nlohmann::json* member(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (j.contains(k)) return &j[k];
  return nullptr;
}

/// The published ISCWSA MWD Rev5 table's propagation errata (see parse_error_model).
void correct_rev5_errata(ErrorModel& m) {
  auto find = [&](const char* code, const char* weighting) -> ErrorTerm* {
    for (auto& t : m.terms)
      if (t.code == code && csv::lower(t.weighting) == csv::lower(weighting)) return &t;
    return nullptr;
  };
  ErrorTerm* xym2 = find("XYM2", "XYM2");
  ErrorTerm* xym3e = find("XYM3E", "XYM3L");
  ErrorTerm* xym4e = find("XYM4E", "XYM4L");
  if (!xym3e || !xym4e) return;  // not a Rev5-generation table
  if (xym2 && xym2->propagation == Propagation::Random) {
    xym2->propagation = Propagation::Systematic;
    xym2->erratum = "XYM2 printed R, taken as S (the Rev5 workbook's diagnostics; Rev4 prints S)";
  }
  if (xym4e->propagation == Propagation::Systematic && xym3e->propagation == Propagation::Random) {
    xym4e->propagation = Propagation::Random;
    xym4e->erratum = "XYM4E printed S, taken as R (the Rev5 workbook's diagnostics, as XYM3E)";
  }
}

}  // namespace

namespace {

/// The OWSG table's columns (required: code, magnitude, units, propagation, the three
/// weighting formulas).
struct ModelColumns {
  std::size_t code, mag, unit, prop;
  std::array<std::optional<std::size_t>, 6> formulas;  ///< depth, inc, az, singularity N, E, V
  std::optional<std::size_t> desc, wt, ref, type, comment;
};

ModelColumns model_columns(const csv::Header& h, const std::string& source) {
  ModelColumns c{csv::required_column(h, {"code"}, source), csv::required_column(h, {"magnitude"}, source),
                 csv::required_column(h, {"units", "unit"}, source), csv::required_column(h, {"prop.", "propagation", "prop"}, source),
                 {}, {}, {}, {}, {}, {}};
  c.formulas = {csv::required_column(h, {"depth formula"}, source), csv::required_column(h, {"inclination formula"}, source),
                csv::required_column(h, {"azimuth formula"}, source), csv::find_column(h, {"singularity north formula"}),
                csv::find_column(h, {"singularity east formula"}),
                csv::find_column(h, {"singularity vert. formula", "singularity vertical formula"})};
  c.desc = csv::find_column(h, {"term description", "description"});
  c.wt = csv::find_column(h, {"wt.fn.", "weighting function"});
  c.ref = csv::find_column(h, {"wt.fn. source"});
  c.type = csv::find_column(h, {"type"});
  c.comment = csv::find_column(h, {"wt.fn. comment"});
  return c;
}

/// A term's magnitude in its unit and in SI, refused at its cell when negative, of an
/// unknown unit or beyond any survey tool's.
void read_magnitude(ErrorTerm& e, const csv::Row& r, const ModelColumns& c, const std::string& source) {
  e.magnitude_as_given = csv::parse_number(r.fields[c.mag], source, r.line, r.positions[c.mag], "magnitude");
  if (e.magnitude_as_given < 0)
    throw InputError(source, r.line, r.positions[c.mag], "a magnitude is a 1σ and cannot be negative");
  e.unit = csv::unescape(r.fields[c.unit]);
  const auto si = error_model_unit_to_si(e.unit);
  if (!si)
    throw InputError(source, r.line, r.positions[c.unit],
                     fmt::format("unknown unit '{}' (m, ft, 1/m, 1/ft, deg, rad, deg.nT, nT, m/s2, mg or -)",
                                 csv::excerpt(e.unit)));
  e.magnitude = e.magnitude_as_given * *si;
  if (const auto limit = error_model_unit_limit_si(e.unit); limit && e.magnitude > *limit)
    throw InputError(source, r.line, r.positions[c.mag],
                     fmt::format("a magnitude of {} {} is beyond any survey tool's ({:g} {})",
                                 csv::excerpt(r.fields[c.mag]), csv::excerpt(e.unit), *limit / *si, csv::excerpt(e.unit)));
}

/// The six formula cells, each parsed (a syntax error refused at its cell).
void read_formulas(ErrorTerm& e, const csv::Row& r, const ModelColumns& c, const std::string& source) {
  const auto& vars = error_model_variables();
  const std::array<std::string*, 6> out{&e.depth,          &e.inclination,   &e.azimuth,
                                        &e.singular_north, &e.singular_east, &e.singular_vertical};
  for (std::size_t ci = 0; ci < out.size(); ++ci) {
    if (!c.formulas[ci]) continue;
    const std::size_t col = *c.formulas[ci];
    e.formula_columns[ci] = r.positions[col];
    try {
      *out[ci] = Formula(std::string(r.fields[col]), vars).text();
    } catch (const ArgumentError& err) {
      throw InputError(source, r.line, r.positions[col], err.what());
    }
  }
}

ErrorTerm read_term(const csv::Row& r, const ModelColumns& c, const ErrorModel& m, const std::string& source) {
  ErrorTerm e;
  e.line = r.line;
  e.code = csv::unescape(r.fields[c.code]);
  if (e.code.empty()) throw InputError(source, r.line, r.positions[c.code], "empty term code");
  for (const auto& other : m.terms)
    if (other.code == e.code)
      throw InputError(source, r.line, r.positions[c.code],
                       fmt::format("term '{}' appears twice (first on line {})", csv::excerpt(e.code), other.line));
  if (c.desc) e.description = csv::unescape(r.fields[*c.desc]);
  e.weighting = c.wt ? csv::unescape(r.fields[*c.wt]) : e.code;
  if (c.ref) e.reference = csv::unescape(r.fields[*c.ref]);
  if (c.type) e.type = csv::unescape(r.fields[*c.type]);
  if (c.comment) e.comment = csv::unescape(r.fields[*c.comment]);
  read_magnitude(e, r, c, source);
  const auto prop = propagation_of(std::string(r.fields[c.prop]));
  if (!prop)
    throw InputError(source, r.line, r.positions[c.prop],
                     fmt::format("unsupported propagation '{}' (R, S, W or G)", csv::excerpt(r.fields[c.prop])));
  e.propagation = *prop;
  read_formulas(e, r, c, source);
  return e;
}

}  // namespace

ErrorModel parse_error_model(std::string_view text, const std::string& source, bool errata) {
  const csv::Table t = csv::parse(text, source);
  const ModelColumns c = model_columns(t.header, source);
  ErrorModel m;
  m.source = source;
  for (const auto& r : t.rows) m.terms.push_back(read_term(r, c, m, source));
  if (m.terms.empty()) throw InputError(source, t.header.line, 1, "the model has no terms");
  if (errata) correct_rev5_errata(m);
  return m;
}

ErrorModel read_error_model(const std::filesystem::path& path, bool errata) {
  return parse_error_model(csv::read_csv_text(path, kMaxModelBytes), path.string(), errata);
}

namespace detail {
extern const unsigned char embedded_rev5_model[], embedded_rev5_info[];
extern const std::size_t embedded_rev5_model_size, embedded_rev5_info_size;
}  // namespace detail

ErrorModel builtin_rev5_model() {
  const std::string_view table(reinterpret_cast<const char*>(detail::embedded_rev5_model), detail::embedded_rev5_model_size);
  const std::string_view info(reinterpret_cast<const char*>(detail::embedded_rev5_info), detail::embedded_rev5_info_size);
  ErrorModel m = parse_error_model(table, "ISCWSA MWD Rev5 (built in)");
  m.info = parse_error_model_info(info, "ISCWSA MWD Rev5 (built in)");
  return m;
}

ErrorModelInfo parse_error_model_info(std::string_view text, const std::string& source) {
  const nlohmann::json j = detail::parse_json(text, source);
  if (!j.is_object()) throw InputError(source, 1, 1, "expected a JSON object (the model's header)");
  ErrorModelInfo info;
  if (const auto* n = member(j, {"Short Name", "Long Name"}); n && n->is_string()) info.name = n->get<std::string>();
  if (const auto* r = member(j, {"Revision No"})) {
    if (!r->is_number_integer()) throw InputError(source, 0, 0, "'Revision No' must be an integer");
    info.revision = r->get<int>();
  }
  if (const auto* t = member(j, {"Default Tortusity (rad/m)", "Default Tortuosity (rad/m)"})) {
    if (!t->is_number() || !std::isfinite(t->get<double>()) || t->get<double>() < 0 || t->get<double>() > 0.1)
      throw InputError(source, 0, 0, "'Default Tortuosity (rad/m)' must be a number in 0…0.1 rad/m");
    info.tortuosity_rad_per_m = t->get<double>();
  }
  return info;
}

ErrorModelInfo read_error_model_info(const std::filesystem::path& path) {
  return parse_error_model_info(csv::read_text(path, kMaxModelBytes), path.string());
}

SiteReference parse_site_reference(std::string_view text, const std::string& source) {
  const nlohmann::json root = detail::parse_json(text, source);
  const nlohmann::json& j = root.is_object() && root.contains("reference") ? root["reference"] : root;
  if (!j.is_object()) throw InputError(source, 1, 1, "expected a JSON object of reference data");
  auto number = [&](const char* key, double lo, double hi, std::optional<double> fallback) {
    if (!j.contains(key)) {
      if (fallback) return *fallback;
      throw InputError(source, 0, 0, fmt::format("missing '{}'", key));
    }
    const auto& v = j[key];
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo || v.get<double>() > hi)
      throw InputError(source, 0, 0, fmt::format("'{}' must be a number in {}…{}", key, lo, hi));
    return v.get<double>();
  };
  auto word = [&](const char* key, const char* fallback) {
    if (!j.contains(key)) return std::string(fallback);
    if (!j[key].is_string()) throw InputError(source, 0, 0, fmt::format("'{}' must be a string", key));
    return csv::lower(j[key].get<std::string>());
  };
  SiteReference r;
  r.gravity_m_s2 = number("G (m/s2)", 9.7, 9.9, std::nullopt);
  r.field_nT = number("Btotal (nT)", 10000, 100000, std::nullopt);
  r.dip_rad = deg2rad(number("Dip (deg)", -89.9, 89.9, std::nullopt));
  r.declination_rad = deg2rad(number("Declination (deg)", -180, 180, std::nullopt));
  r.latitude_rad = deg2rad(number("Latitude (deg)", -90, 90, 0.0));
  r.convergence_rad = deg2rad(number("Convergence (deg)", -180, 180, 0.0));
  r.vertical_inc_limit_rad = deg2rad(number("Vertical Inc Limit (deg)", 1e-9, 5, 0.0001));
  r.feet_to_m = number("Feet to metres conversion", 0.3, 0.31, 0.3048);
  const std::string ref = word("Azimuth Ref", "true");
  if (ref != "true" && ref != "grid") throw InputError(source, 0, 0, "'Azimuth Ref' must be TRUE or GRID");
  r.grid_azimuth = ref == "grid";
  const std::string units = word("Depth Units", "m");
  if (units != "m" && units != "ft") throw InputError(source, 0, 0, "'Depth Units' must be m or ft");
  r.feet = units == "ft";
  if (j.contains("Btotal sigma (nT)")) r.field_sigma_nT = number("Btotal sigma (nT)", 0, 10000, std::nullopt);
  if (j.contains("Dip sigma (deg)")) r.dip_sigma_rad = deg2rad(number("Dip sigma (deg)", 0, 90, std::nullopt));
  if (j.contains("Declination sigma (deg)"))
    r.declination_sigma_rad = deg2rad(number("Declination sigma (deg)", 0, 180, std::nullopt));
  return r;
}

std::string error_model_to_csv(const ErrorModel& model) {
  std::string out =
      "No,Code,Term Description,Wt.Fn.,Wt.Fn. Source,Type,Magnitude,Units,Prop.,P1,P2,P3,Wt.Fn. Comment,Depth Formula,"
      "Inclination Formula,Azimuth Formula,Singularity North Formula,Singularity East Formula,Singularity Vert. Formula\n";
  std::size_t no = 0;
  for (const auto& t : model.terms) {
    if (!std::isfinite(t.magnitude_as_given)) throw ArgumentError(fmt::format("term {}: magnitude not finite", t.code));
    const Propagation p = t.propagation;
    const char* flags = p == Propagation::Random ? "0,0,0" : p == Propagation::Systematic ? "1,0,0"
                        : p == Propagation::PerWell                          ? "1,1,0"
                                                                             : "1,1,1";
    out += fmt::format("{},{},{},{},{},{},{:.9g},{},{},{},{},{},{},{},{},{},{}\n", ++no, csv_field(t.code),
                       csv_field(t.description), csv_field(t.weighting), csv_field(t.reference), csv_field(t.type),
                       t.magnitude_as_given, csv_field(t.unit), to_string(p), flags, csv_field(t.comment),
                       csv_field(t.depth), csv_field(t.inclination), csv_field(t.azimuth), csv_field(t.singular_north),
                       csv_field(t.singular_east), csv_field(t.singular_vertical));
  }
  return out;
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
  return parse_site_reference(csv::read_text(path, kMaxModelBytes), path.string());
}

std::vector<BoreStation> parse_bore_stations(std::string_view text, const std::string& source,
                                             const SiteReference& reference, StationUnits* units) {
  const csv::Table t = csv::parse(text, source);
  const auto& h = t.header;
  // The ISCWSA layout (md in the reference's units, true or grid azimuth) or a survey result.
  const auto c_md = csv::find_column(h, {"md"});
  const auto c_mdm = csv::find_column(h, {"md_m"});
  const bool survey = !c_md && c_mdm;
  if (!c_md && !c_mdm) {
    if (csv::find_column(h, {"acc_x"}))
      throw InputError(source, h.line, 1,
                       "missing column 'md': these are raw readings (acc_x …); give the stations' angles: a survey "
                       "result (hddcal survey … -o STATIONS.csv) or md,inclination_deg,azimuth_true_deg");
    throw InputError(source, h.line, 1, "missing column 'md' (or 'md_m' of a survey result)");
  }
  const std::size_t md = c_md ? *c_md : *c_mdm;
  const std::size_t inc = csv::required_column(h, {"inclination_deg"}, source);
  const std::size_t az = survey ? csv::required_column(h, {"azimuth_deg"}, source) : csv::required_column(h, {"azimuth_true_deg"}, source);
  const double to_m = survey ? 1.0 : reference.depth_to_m();
  const double turn = survey ? reference.declination_rad : (reference.grid_azimuth ? reference.convergence_rad : 0.0);
  if (units) *units = StationUnits{to_m, turn};
  // A survey result's inclination is 90° + pitch (formats.md); an old one's 90° − pitch.
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  const std::size_t c_pitch = survey ? csv::find_column(h, {"pitch_deg"}).value_or(kNone) : kNone;
  std::vector<BoreStation> out;
  out.reserve(t.rows.size());
  for (const auto& r : t.rows) {
    BoreStation s;
    s.md_text = std::string(r.fields[md]);
    s.md_m = csv::parse_number(r.fields[md], source, r.line, r.positions[md], "measured depth") * to_m;
    const double i = csv::parse_number(r.fields[inc], source, r.line, r.positions[inc], "inclination");
    if (i < 0 || i > 180) throw InputError(source, r.line, r.positions[inc], "an inclination lies in 0…180°");
    if (c_pitch != kNone) {
      const double pitch = csv::parse_number(r.fields[c_pitch], source, r.line, r.positions[c_pitch], "pitch");
      if (std::abs(i - (90.0 + pitch)) > kInclinationPitchTolDeg)
        throw InputError(source, r.line, r.positions[inc],
                         fmt::format("inclination_deg {} is not 90° + pitch_deg ({}): a survey result of the old "
                                     "convention (90° − pitch) turns the bore upside down; survey it again",
                                     csv::excerpt(r.fields[inc]), csv::excerpt(r.fields[c_pitch])));
    }
    const double a = csv::parse_number(r.fields[az], source, r.line, r.positions[az], "azimuth");
    if (a < -360 || a > 720) throw InputError(source, r.line, r.positions[az], "an azimuth lies in 0…360°");
    if (std::abs(s.md_m) > kMaxDepthM)
      throw InputError(source, r.line, r.positions[md], fmt::format("a measured depth beyond {} km", kMaxDepthM / 1000));
    if (!out.empty() && !(s.md_m > out.back().md_m))
      throw InputError(source, r.line, r.positions[md],
                       fmt::format("the measured depth must increase from station to station ({} after {})",
                                   csv::excerpt(s.md_text), csv::excerpt(out.back().md_text)));
    s.inclination_rad = deg2rad(i);
    double azimuth = deg2rad(a) + turn;
    azimuth = std::fmod(azimuth, 2 * kPi);
    if (azimuth < 0) azimuth += 2 * kPi;
    s.azimuth_rad = azimuth;
    if (!out.empty()) check_course(out.back(), s, source, r.line, r.positions[inc]);
    out.push_back(std::move(s));
  }
  if (out.size() < 2) throw InputError(source, h.line, 1, "a bore path needs at least two stations");
  check_not_radians(out, source, h.line, h.positions[inc]);
  return out;
}

std::vector<BoreStation> read_bore_stations(const std::filesystem::path& path, const SiteReference& reference,
                                            StationUnits* units) {
  return parse_bore_stations(csv::read_csv_text(path, kMaxModelBytes), path.string(), reference, units);
}

TieOn tie_on_from(const std::vector<double>& v, const StationUnits& units, const std::string& what) {
  if (v.size() != 6) throw ArgumentError(what + ": six numbers MD,INC,AZ,NORTH,EAST,TVD expected");
  for (double x : v)
    if (!std::isfinite(x)) throw ArgumentError(what + ": every number must be finite");
  // A tie-on straight up (180°) is no bore's; 0° is the top of a vertical hole.
  if (v[1] < 0 || v[1] >= 180)
    throw ArgumentError(fmt::format("{}: the inclination {:g}° lies outside 0…180° (0 straight down, 90 level)", what, v[1]));
  if (v[2] < 0 || v[2] > 360)
    throw ArgumentError(fmt::format("{}: the azimuth {:g}° lies outside 0…360° (clockwise from north)", what, v[2]));
  if (v[0] < 0) throw ArgumentError(fmt::format("{}: the md {:g} is negative (md counts from the rig's reference)", what, v[0]));
  if (std::abs(v[0] * units.depth_to_m) > kMaxDepthM || Eigen::Vector3d(v[3], v[4], v[5]).cwiseAbs().maxCoeff() > kMaxDepthM)
    throw ArgumentError(fmt::format("{}: a depth or position beyond {} km", what, kMaxDepthM / 1000));
  if (std::abs(v[5]) > kMaxTvdM)
    throw ArgumentError(fmt::format("{}: the TVD {:g} m lies beyond {:g} km of the surface (the deepest wells reach 12 km)",
                                    what, v[5], kMaxTvdM / 1000));
  TieOn t;
  t.station.md_m = v[0] * units.depth_to_m;
  t.station.md_text = fmt::format("{:g}", v[0]);
  t.station.inclination_rad = deg2rad(v[1]);
  double azimuth = std::fmod(deg2rad(v[2]) + units.azimuth_turn_rad, 2 * kPi);
  if (azimuth < 0) azimuth += 2 * kPi;
  t.station.azimuth_rad = azimuth;
  t.position_N = Eigen::Vector3d(v[3], v[4], v[5]);
  return t;
}

}  // namespace hddcal
