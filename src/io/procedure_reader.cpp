// Procedure CSV reader (formats.md, "Procedure recording").
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <optional>
#include <set>
#include <tuple>

#include "hddcal/core/statistics.hpp"
#include "io/csv.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"

namespace hddcal {
namespace {

/// Units: catch an accelerometer in g or m/s², a magnetometer in µT or G, by the median
/// magnitude of each triad's readings.
void check_units(const Recording& rec, const std::vector<csv::UnitTriad>& triads, const csv::Row& first, const std::string& source,
                 const ReadOptions& options) {
  for (std::size_t k = 0; k < triads.size(); ++k) {
    std::vector<double> norms;
    for (const auto& s : rec.steps) norms.push_back(s.readings[k].norm());
    const double med = median(norms);
    const bool acc = triads[k].triad.kind == TriadKind::Accelerometer;
    const double lo = acc ? options.min_gravity_mg : options.min_field_nT;
    const double hi = acc ? options.max_gravity_mg : options.max_field_nT;
    if (med < lo || med > hi) {
      std::string hint;
      if (acc && med > 0.5 && med < 2.0) hint = "; it looks like g";
      else if (acc && med > 5 && med < 20) hint = "; it looks like m/s²";
      else if (!acc && med > 10 && med < 100) hint = "; it looks like µT";
      throw InputError(source, first.line, first.positions[triads[k].columns.col[0]],
                       fmt::format("{} '{}' readings have a median magnitude of {:.4g}, expected {} to {} {}{}",
                                   acc ? "accelerometer" : "magnetometer", triads[k].triad.name, med, lo, hi,
                                   triads[k].triad.unit(), hint));
    }
  }
}

}  // namespace

Recording parse_procedure(std::string_view text, const std::string& source,
                          const ReadOptions& options) {
  csv::Table table = csv::parse(text, source);  // header, rows, positions; throws InputError
  const auto& header = table.header;
  auto fail = [&](std::size_t line, std::size_t column, const std::string& what) -> InputError {
    return InputError(source, line, column, what);
  };

  auto find = [&](const std::string& name) -> std::optional<std::size_t> {
    for (std::size_t c = 0; c < header.names.size(); ++c)
      if (header.names[c] == name) return c;
    return std::nullopt;
  };
  const auto col_rotation = find("rotation");
  const auto col_step = find("step");
  const auto col_angle = find("angle_deg");
  const auto col_group = find("group");
  const auto col_time = find("time_s");
  if (!col_rotation) throw fail(header.line, 1, "missing column 'rotation'");
  if (!col_step) throw fail(header.line, 1, "missing column 'step'");

  const std::vector<csv::UnitTriad> triads = csv::find_unit_triads(header, source);

  Recording rec;
  rec.source = source;
  for (const auto& t : triads) rec.triads.push_back(t.triad);

  if (table.rows.empty()) throw fail(header.line, 1, "header only: the file has no data rows");

  std::set<std::tuple<StepKind, std::string, int>> seen;
  for (const auto& row : table.rows) {
    auto field = [&](std::size_t c) { return row.fields[c]; };
    Step step;
    step.line = row.line;
    if (const auto kind = step_kind_from_string(field(*col_rotation))) step.rotation = *kind;
    else
      throw fail(row.line, row.positions[*col_rotation],
                 fmt::format("unknown rotation '{}' (expected roll, azimuth or static)",
                             std::string(field(*col_rotation))));
    if (col_group) step.group = std::string(field(*col_group));

    const auto step_text = field(*col_step);
    long long idx = 0;
    const auto [p, ec] = std::from_chars(step_text.data(), step_text.data() + step_text.size(), idx);
    if (ec != std::errc() || p != step_text.data() + step_text.size() || idx < 0 || idx > 1000000)
      throw fail(row.line, row.positions[*col_step],
                 fmt::format("step must be a non-negative integer, found '{}'", std::string(step_text)));
    step.index = static_cast<int>(idx);
    if (!seen.insert({step.rotation, step.group, step.index}).second)
      throw fail(row.line, row.positions[*col_step],
                 fmt::format("duplicate step {} of the {} rotation{}", step.index,
                             to_string(step.rotation),
                             step.group.empty() ? "" : " (group '" + step.group + "')"));

    auto number = [&](std::size_t c, const char* what) {
      return csv::parse_number(field(c), source, row.line, row.positions[c], what);
    };
    if (col_angle && !field(*col_angle).empty()) step.nominal_deg = number(*col_angle, "angle_deg");
    if (col_time && !field(*col_time).empty()) step.time_s = number(*col_time, "time_s");
    for (const auto& t : triads) {
      Eigen::Vector3d v;
      for (int a = 0; a < 3; ++a) {
        if (field(t.columns.col[a]).empty())
          throw fail(row.line, row.positions[t.columns.col[a]],
                     fmt::format("empty value in column '{}'", header.names[t.columns.col[a]]));
        v[a] = number(t.columns.col[a], header.names[t.columns.col[a]].c_str());
      }
      step.readings.push_back(v);
    }
    rec.steps.push_back(std::move(step));
  }

  check_units(rec, triads, table.rows.front(), source, options);
  rec.sort_steps();
  return rec;
}

Recording read_procedure(const std::filesystem::path& path, const ReadOptions& options) {
  return parse_procedure(csv::read_text(path), path.string(), options);
}

}  // namespace hddcal
