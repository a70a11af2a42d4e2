// The ISCWSA error model's format: the OWSG model table (reader and writer) and its header.
#include "hddcal/io/error_model_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <regex>

#include "hddcal/core/edit_distance.hpp"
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

/// The OWSG Set A sheets' XYM3E azimuth sign (see parse_error_model): a tilt of the tool's
/// axis toward north moves the inclination by +ε cos I cos A and the azimuth by
/// −ε cos I sin A / sin I (SPE 90408; the Rev5 workbook's XYM3E), where the sheets print +.
/// Checked at I = A = 45°: both weights positive is the misprint, and the azimuth formula is
/// negated.
void correct_xym3e_sign(ErrorModel& m) {
  for (auto& t : m.terms) {
    if (t.code != "XYM3E" || t.inclination.empty() || t.azimuth.empty()) continue;
    std::vector<double> v(error_model_variables().size(), 0.0);
    const auto& names = error_model_variables();
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string& n = names[i];
      if (n == "inc" || n == "azt" || n == "azm" || n == "az" || n == "incprev" || n == "azprev") v[i] = std::numbers::pi / 4;
      if (n == "md") v[i] = 110.0;
      if (n == "mdprev") v[i] = 100.0;
      if (n == "bfield") v[i] = 50000.0;
      if (n == "gfield") v[i] = 9.80665;
    }
    const double wi = Formula(t.inclination, names).evaluate(v), wa = Formula(t.azimuth, names).evaluate(v);
    if (!(wi > 0 && wa > 0)) continue;
    t.azimuth = "-(" + t.azimuth + ")";
    t.erratum = "XYM3E's azimuth formula printed with +, taken with − (a tilt toward north: SPE 90408, the Rev5 workbook)";
  }
}

/// The published ISCWSA MWD Rev5 table's propagation errata (see parse_error_model).
void correct_rev5_errata(ErrorModel& m) {
  auto find = [&](const char* code, const char* weighting) -> ErrorTerm* {
    for (auto& t : m.terms)
      if (t.code == code && csv::lower(t.weighting) == csv::lower(weighting)) return &t;
    return nullptr;
  };
  correct_xym3e_sign(m);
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

namespace {

/// The header row of a model table: the first row with a `Code` and a `Magnitude` cell.
struct TableStart {
  std::size_t row = 0, column = 0;  ///< the row's index and the table's first column (`No`, else `Code`)
};
std::optional<TableStart> find_table(const std::vector<csv::Row>& rows) {
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& f = rows[r].fields;
    std::optional<std::size_t> code;
    bool magnitude = false;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string name = csv::lower(f[i]);
      if (name == "code" && !code) code = i;
      magnitude = magnitude || name == "magnitude";
    }
    if (code && magnitude)
      return TableStart{r, *code > 0 && csv::lower(f[*code - 1]) == "no" ? *code - 1 : *code};
  }
  return std::nullopt;
}

/// "1 deg / 100 ft", "0.000572615 rad/m", "1°/30m": a tortuosity in rad/m, unset when the
/// text is none of these.
std::optional<double> parse_tortuosity(const std::string& text) {
  static const std::regex re(R"(^\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(deg|degrees|°|rad)\s*/\s*([0-9]*\.?[0-9]+)?\s*(ft|feet|m|metres|meters)\s*$)",
                             std::regex::icase);
  std::smatch m;
  if (!std::regex_match(text, m, re)) return std::nullopt;
  const double angle = std::stod(m[1].str()) * (csv::lower(m[2].str()) == "rad" ? 1.0 : std::numbers::pi / 180.0);
  const double per = m[3].matched ? std::stod(m[3].str()) : 1.0;
  const std::string unit = csv::lower(m[4].str());
  const double length_m = per * (unit == "ft" || unit == "feet" ? 0.3048 : 1.0);
  if (!(length_m > 0)) return std::nullopt;
  return angle / length_m;
}

/// The key/value cells left of the table (an OWSG sheet's header block): "Short Name:",
/// "Revision No:", "XCL Tortuosity:", … Other keys are kept by the sheet and not read.
void read_sheet_header(const std::vector<csv::Row>& rows, std::size_t table_column, ErrorModelInfo& info,
                       const std::string& source) {
  for (const auto& r : rows)
    for (std::size_t i = 0; i + 1 < std::min(table_column, r.fields.size()); ++i) {
      const std::string_view cell = r.fields[i];
      if (cell.size() < 2 || cell.back() != ':') continue;
      const std::string key = csv::lower(cell.substr(0, cell.size() - 1));
      const std::string value = csv::unescape(r.fields[i + 1]);
      const std::size_t col = r.positions[i + 1];
      if (key == "short name") info.name = value;
      else if (key == "long name") info.long_name = value;
      else if (key == "owsg prefix") info.prefix = value;
      else if (key == "application") info.application = value;
      else if (key == "revision no") {
        const double rev = csv::parse_number(r.fields[i + 1], source, r.line, col, "Revision No");
        if (!(rev >= 0 && rev <= 100)) throw InputError(source, r.line, col, "Revision No: expected a number of 0 to 100");
        info.revision = rev;
      } else if (key == "xcl tortuosity" || key == "default tortuosity" || key == "default tortusity") {
        const auto t = parse_tortuosity(value);
        if (!t || *t > 0.1)
          throw InputError(source, r.line, col,
                           fmt::format("{}: '{}' is not a tortuosity (an angle per length: 1 deg / 100 ft, 0.0005726 rad/m; "
                                       "at most 0.1 rad/m)",
                                       csv::excerpt(cell.substr(0, cell.size() - 1)), csv::excerpt(value)));
        info.tortuosity_rad_per_m = *t;
      }
    }
}

/// An OWSG sheet saved as CSV: the header block at its left, the table beside it, rows of
/// different lengths (a spreadsheet leaves trailing empty cells out).
ErrorModel parse_sheet(const std::vector<csv::Row>& rows, const TableStart& start, const std::string& source) {
  const csv::Row& h = rows[start.row];
  csv::Header header;
  header.line = h.line;
  std::size_t end = h.fields.size();
  while (end > start.column && h.fields[end - 1].empty()) --end;
  for (std::size_t i = start.column; i < end; ++i) {
    if (h.fields[i].empty()) throw InputError(source, h.line, h.positions[i], "empty column name in the header");
    header.names.push_back(csv::lower(h.fields[i]));
    header.positions.push_back(h.positions[i]);
  }
  const ModelColumns c = model_columns(header, source);
  ErrorModel m;
  m.source = source;
  for (std::size_t r = start.row + 1; r < rows.size(); ++r) {
    const csv::Row& in = rows[r];
    csv::Row row;
    row.line = in.line;
    bool any = false;
    for (std::size_t i = start.column; i < in.fields.size(); ++i) {
      if (i - start.column >= header.names.size()) {
        if (!in.fields[i].empty())
          throw InputError(source, in.line, in.positions[i],
                           fmt::format("a cell beyond the table's {} columns", header.names.size()));
        continue;
      }
      row.fields.push_back(in.fields[i]);
      row.positions.push_back(in.positions[i]);
      any = any || !in.fields[i].empty();
    }
    if (!any) continue;  // a row of the header block alone
    const std::size_t next = row.positions.empty() ? 1 : row.positions.back() + row.fields.back().size() + 1;
    while (row.fields.size() < header.names.size()) row.fields.emplace_back(), row.positions.push_back(next);
    m.terms.push_back(read_term(row, c, m, source));
  }
  if (m.terms.empty()) throw InputError(source, h.line, h.positions[start.column], "the model has no terms");
  read_sheet_header(rows, start.column, m.info, source);
  return m;
}

}  // namespace

ErrorModel parse_error_model(std::string_view text, const std::string& source, bool errata) {
  const std::vector<csv::Row> rows = csv::parse_rows(text, source);
  const auto start = find_table(rows);
  // A sheet: the table below or beside a header block. Otherwise a plain table, read strictly.
  const bool sheet = start && (start->column > 0 || (start->row > 0 && !rows[0].fields[0].starts_with("#")));
  ErrorModel m;
  if (sheet) {
    m = parse_sheet(rows, *start, source);
  } else {
    const csv::Table t = csv::parse(text, source);
    const ModelColumns c = model_columns(t.header, source);
    m.source = source;
    for (const auto& r : t.rows) m.terms.push_back(read_term(r, c, m, source));
    if (m.terms.empty()) throw InputError(source, t.header.line, 1, "the model has no terms");
  }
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

namespace detail {
struct EmbeddedSheet {
  const char* name;
  const unsigned char* data;
  const std::size_t* size;
};
extern const EmbeddedSheet embedded_owsg_sheets[];
}  // namespace detail

namespace {
constexpr const char* kRev5Name = "ISCWSA-MWD-Rev5";
std::string upper_name(std::string_view s) {
  std::string u(s);
  for (auto& ch : u) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return u;
}
ErrorModel owsg_sheet(const detail::EmbeddedSheet& e) {
  const std::string_view text(reinterpret_cast<const char*>(e.data), *e.size);
  ErrorModel m = parse_error_model(text, fmt::format("{} (OWSG Set A, built in)", e.name));
  if (m.info.name.empty()) m.info.name = e.name;
  return m;
}
}  // namespace

std::vector<BuiltinModelEntry> builtin_error_models() {
  std::vector<BuiltinModelEntry> out;
  const ErrorModel rev5 = builtin_rev5_model();
  out.push_back({kRev5Name, "ISCWSA MWD Rev5 (the ISCWSA's example model; also `MWD`)", "", "MWD, the ISCWSA's model",
                 rev5.info.revision, rev5.terms.size()});
  for (const auto* e = detail::embedded_owsg_sheets; e->name; ++e) {
    const ErrorModel m = owsg_sheet(*e);
    out.push_back({e->name, m.info.long_name, m.info.prefix, m.info.application, m.info.revision, m.terms.size()});
  }
  // In the Set A's order (its prefixes A001Mc, A002Mc, …), the ISCWSA model first.
  std::stable_sort(out.begin() + 1, out.end(), [](const auto& x, const auto& y) { return x.prefix < y.prefix; });
  return out;
}

ErrorModel builtin_error_model(std::string_view name) {
  const std::string want = upper_name(name);
  if (want == upper_name(kRev5Name) || want == "MWD" || want == "ISCWSA MWD REV5") return builtin_rev5_model();
  std::vector<std::string> names{kRev5Name};
  for (const auto* e = detail::embedded_owsg_sheets; e->name; ++e) {
    if (upper_name(e->name) == want) return owsg_sheet(*e);
    names.emplace_back(e->name);
  }
  std::string nearest = names.front(), list;
  std::size_t best = std::string::npos;
  for (const auto& n : names) {
    list += (list.empty() ? "" : ", ") + n;
    if (const std::size_t d = edit_distance(upper_name(n), want); d < best) best = d, nearest = n;
  }
  throw ArgumentError(fmt::format("no tool model named '{}'{} (`hddcal models` lists them: {})", excerpt(std::string(name)),
                                  best <= 3 ? fmt::format("; did you mean {}?", nearest) : std::string(), list));
}

ErrorModel load_error_model(const std::filesystem::path& path, bool errata) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) || csv::lower(path.extension().string()) == ".csv" || path.filename().empty())
    return read_error_model(path, errata);
  try {
    return builtin_error_model(path.filename().string());
  } catch (const ArgumentError& e) {
    throw InputError(path.string(), 0, 0, fmt::format("no such file, and {}", e.what()));
  }
}

ErrorModelInfo parse_error_model_info(std::string_view text, const std::string& source) {
  const nlohmann::json j = detail::parse_json(text, source);
  if (!j.is_object()) throw InputError(source, 1, 1, "expected a JSON object (the model's header)");
  const detail::JsonFields in(source);
  ErrorModelInfo info;
  if (const auto* n = member(j, {"Short Name", "Long Name"}); n && n->is_string()) info.name = n->get<std::string>();
  if (const auto* r = member(j, {"Revision No"})) {
    if (!r->is_number() || !(r->get<double>() >= 0 && r->get<double>() <= 100))
      throw in.error("Revision No", "expected a number of 0 to 100 (5, 5.1)");
    info.revision = r->get<double>();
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
