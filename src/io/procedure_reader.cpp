// Procedure CSV reader (formats.md, "Procedure recording").
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <optional>
#include <set>
#include <tuple>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/statistics.hpp"
#include "io/csv.hpp"
#include "io/plausibility.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"

namespace hddcal {
namespace {

/// Largest step index accepted (a procedure has tens of steps; a segmented log thousands).
constexpr long long kMaxStepIndex = 1000000;

}  // namespace

namespace {

/// The procedure's columns: rotation and step (required), angle_deg, group, time_s, time_utc,
/// temperature_c, the triads.
struct ProcedureColumns {
  std::size_t rotation = 0, step = 0;
  std::optional<std::size_t> angle, group, time, time_utc, temperature;
  std::vector<csv::UnitTriad> triads;
};

ProcedureColumns procedure_columns(const csv::Header& header, const std::string& source) {
  auto find = [&](const std::string& name) -> std::optional<std::size_t> {
    for (std::size_t c = 0; c < header.names.size(); ++c)
      if (header.names[c] == name) return c;
    return std::nullopt;
  };
  ProcedureColumns c;
  const auto rotation = find("rotation"), step = find("step");
  if (!rotation) throw InputError(source, header.line, 1, "missing column 'rotation'");
  if (!step) throw InputError(source, header.line, 1, "missing column 'step'");
  c.rotation = *rotation, c.step = *step;
  c.angle = find("angle_deg"), c.group = find("group"), c.time = find("time_s"), c.time_utc = find("time_utc");
  c.temperature = find("temperature_c");
  c.triads = csv::find_unit_triads(header, source);
  return c;
}

/// One row as a step; `seen` refuses a step given twice.
Step procedure_step(const csv::Row& row, const csv::Header& header, const ProcedureColumns& c,
                    const std::string& source, std::set<std::tuple<StepKind, std::string, int>>& seen) {
  auto field = [&](std::size_t i) { return row.fields[i]; };
  Step step;
  step.line = row.line;
  if (const auto kind = step_kind_from_string(field(c.rotation))) step.rotation = *kind;
  else
    throw InputError(source, row.line, row.positions[c.rotation],
                     fmt::format("unknown rotation '{}' (expected roll, azimuth or static)", csv::excerpt(field(c.rotation))));
  if (c.group) step.group = std::string(field(*c.group));
  const auto step_text = field(c.step);
  long long idx = 0;
  const auto [p, ec] = std::from_chars(step_text.data(), step_text.data() + step_text.size(), idx);
  if (ec != std::errc() || p != step_text.data() + step_text.size() || idx < 0 || idx > kMaxStepIndex)
    throw InputError(source, row.line, row.positions[c.step],
                     fmt::format("step must be an integer from 0 to {}, found '{}'", kMaxStepIndex, csv::excerpt(step_text)));
  step.index = static_cast<int>(idx);
  if (!seen.insert({step.rotation, step.group, step.index}).second)
    throw InputError(source, row.line, row.positions[c.step],
                     fmt::format("duplicate step {} of the {} rotation{}", step.index, to_string(step.rotation),
                                 step.group.empty() ? "" : " (group '" + step.group + "')"));
  auto number = [&](std::size_t i, const char* what) {
    return csv::parse_number(field(i), source, row.line, row.positions[i], what);
  };
  if (c.angle && !field(*c.angle).empty()) step.nominal_deg = number(*c.angle, "angle_deg");
  if (c.time && !field(*c.time).empty()) step.time_s = number(*c.time, "time_s");
  if (c.time_utc && !field(*c.time_utc).empty()) {
    try {
      step.time_utc_s = parse_iso_utc(field(*c.time_utc));
    } catch (const ArgumentError& e) {
      throw InputError(source, row.line, row.positions[*c.time_utc], e.what());
    }
  }
  if (c.temperature && !field(*c.temperature).empty())
    step.temperature_c = csv::parse_temperature(field(*c.temperature), source, row.line, row.positions[*c.temperature]);
  for (const auto& t : c.triads) {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a) {
      if (field(t.columns.col[a]).empty())
        throw InputError(source, row.line, row.positions[t.columns.col[a]],
                         fmt::format("empty value in column '{}'", header.names[t.columns.col[a]]));
      v[a] = number(t.columns.col[a], header.names[t.columns.col[a]].c_str());
    }
    step.readings.push_back(v);
  }
  return step;
}

}  // namespace

Recording parse_procedure(std::string_view text, const std::string& source, const ReadOptions& options) {
  options.validate();
  const csv::Table table = csv::parse(text, source);  // header, rows, positions; throws InputError
  const ProcedureColumns c = procedure_columns(table.header, source);
  Recording rec;
  rec.source = source;
  for (const auto& t : c.triads) rec.triads.push_back(t.triad);
  if (table.rows.empty()) throw InputError(source, table.header.line, 1, "header only: the file has no data rows");
  std::set<std::tuple<StepKind, std::string, int>> seen;
  for (const auto& row : table.rows) rec.steps.push_back(procedure_step(row, table.header, c, source, seen));
  std::vector<std::vector<Eigen::Vector3d>> per_triad(c.triads.size());
  for (const auto& st : rec.steps)
    for (std::size_t k = 0; k < c.triads.size(); ++k) per_triad[k].push_back(st.readings[k]);
  detail::check_units(c.triads, per_triad, table.rows.front(), source, options);
  // Then each reading (after the units, whose error says more when the whole file is off).
  for (std::size_t i = 0; i < table.rows.size(); ++i)
    for (std::size_t k = 0; k < c.triads.size(); ++k)
      detail::check_reading(rec.steps[i].readings[k], c.triads[k].triad.kind, false, c.triads[k].triad.name,
                            table.rows[i], c.triads[k].columns, source, options);
  rec.sort_steps();
  return rec;
}

std::string read_procedure_text(const std::filesystem::path& path, const ReadOptions& options) {
  return csv::read_csv_text(path, csv::kMaxProcedureBytes, options.stop);
}

Recording read_procedure(const std::filesystem::path& path, const ReadOptions& options) {
  return parse_procedure(read_procedure_text(path, options), path.string(), options);
}

}  // namespace hddcal
