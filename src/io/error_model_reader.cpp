// The ISCWSA error model's format: the OWSG model table (reader and writer) and its header.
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
#include "io/json_fields.hpp"
#include "io/json_input.hpp"

namespace hddcal {

namespace {

/// Size limit of the inputs here (bytes): a model table has tens of rows; a well has at most
/// tens of thousands of stations (16 MiB is ~500,000 ISCWSA rows, whose per-source
/// covariances take ~1.3 GB).
constexpr std::uintmax_t kMaxModelBytes = std::uintmax_t{16} << 20;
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
  const detail::JsonFields in(source);
  ErrorModelInfo info;
  if (const auto* n = member(j, {"Short Name", "Long Name"}); n && n->is_string()) info.name = n->get<std::string>();
  if (const auto* r = member(j, {"Revision No"})) {
    if (!r->is_number_integer()) throw in.error("Revision No", "expected an integer");
    info.revision = r->get<int>();
  }
  if (const auto* t = member(j, {"Default Tortusity (rad/m)", "Default Tortuosity (rad/m)"}))
    info.tortuosity_rad_per_m = in.number_in(*t, "Default Tortuosity (rad/m)", 0, 0.1, "rad/m");
  return info;
}

ErrorModelInfo read_error_model_info(const std::filesystem::path& path) {
  return parse_error_model_info(csv::read_text(path, kMaxModelBytes), path.string());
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

}  // namespace hddcal
