// Reader of any recording with triad columns (procedure or tracking, formats.md).
#include <fmt/format.h>

#include <algorithm>

#include "io/csv.hpp"
#include "io/plausibility.hpp"
#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/statistics.hpp"
#include "hddcal/io/io.hpp"

namespace hddcal {

namespace {

/// A station's md_m: a number (empty where a row has none), 0…100 km; what survey passes on to
/// path as the stations' depths.
void check_md(const csv::Row& row, std::size_t col, const std::string& source) {
  if (!row.fields[col].empty()) csv::parse_md(row.fields[col], source, row.line, row.positions[col]);
}

/// The column of that name, where the header has one.
std::optional<std::size_t> column_of(const csv::Header& h, const char* name) {
  const auto it = std::find(h.names.begin(), h.names.end(), name);
  return it == h.names.end() ? std::nullopt : std::optional<std::size_t>(static_cast<std::size_t>(it - h.names.begin()));
}

/// The row's time in UTC at column `c`; InputError at its place when it is not one.
double utc_field(const csv::Row& row, std::size_t c, const std::string& source) {
  try {
    return parse_iso_utc(row.fields[c]);
  } catch (const ArgumentError& e) {
    throw InputError(source, row.line, row.positions[c], e.what());
  }
}

}  // namespace

SensorLog parse_sensor_log(std::string_view text, const std::string& source, const ReadOptions& options) {
  options.validate();
  const csv::Table table = csv::parse(text, source);
  const auto& h = table.header;
  SensorLog log;
  log.source = source;
  const auto unit = csv::find_unit_triads(h, source);
  const auto coils = csv::find_triads(h, source, "coil");
  for (const auto& t : unit) log.triads.push_back(t.triad);
  for (const auto& t : coils) log.coils.push_back(t.name);
  std::vector<std::size_t> id_cols, moment_cols;
  for (const char* id : {"rotation", "group", "step", "epoch", "station", "md_m", "direction"})
    for (std::size_t c = 0; c < h.names.size(); ++c)
      if (h.names[c] == id) log.id_names.push_back(id), id_cols.push_back(c);
  for (const char* m : {"coil_m_n", "coil_m_e", "coil_m_d"})
    if (const auto c = column_of(h, m)) moment_cols.push_back(*c);
  const auto temperature_col = column_of(h, "temperature_c"), time_col = column_of(h, "time_utc"),
             seconds_col = column_of(h, "time_s");
  if (!moment_cols.empty() && moment_cols.size() != 3)
    throw InputError(source, h.line, 1, "the coil moment needs all of 'coil_m_n', 'coil_m_e', 'coil_m_d'");
  if (table.rows.empty()) throw InputError(source, h.line, 1, "header only: the file has no data rows");

  auto triad = [&](const csv::Row& row, const csv::TriadColumns& t) {
    Eigen::Vector3d v;
    for (int a = 0; a < 3; ++a)
      v[a] = csv::parse_number(row.fields[t.col[a]], source, row.line, row.positions[t.col[a]],
                               h.names[t.col[a]].c_str());
    return v;
  };
  for (const auto& row : table.rows) {
    SensorLog::Row r;
    r.line = row.line;
    for (std::size_t i = 0; i < id_cols.size(); ++i) {
      detail::check_identifier(row.fields[id_cols[i]], row, id_cols[i], log.id_names[i], source);
      if (log.id_names[i] == "md_m") check_md(row, id_cols[i], source);
      r.ids.emplace_back(row.fields[id_cols[i]]);
    }
    for (const auto& t : unit) r.readings.push_back(triad(row, t.columns));
    if (time_col && !row.fields[*time_col].empty()) r.time_utc_s = utc_field(row, *time_col, source);
    if (seconds_col && !row.fields[*seconds_col].empty())
      r.time_s = csv::parse_number(row.fields[*seconds_col], source, row.line, row.positions[*seconds_col], "time_s");
    if (temperature_col && !row.fields[*temperature_col].empty())
      r.temperature_c = csv::parse_temperature(row.fields[*temperature_col], source, row.line, row.positions[*temperature_col]);
    for (const auto& t : coils) r.coil.push_back(triad(row, t));
    if (!moment_cols.empty()) {
      Eigen::Vector3d m;
      for (int a = 0; a < 3; ++a)
        m[a] = csv::parse_number(row.fields[moment_cols[a]], source, row.line, row.positions[moment_cols[a]],
                                 h.names[moment_cols[a]].c_str());
      detail::check_moment(m, row, moment_cols.data(), source, options);
      r.coil_moment_N = m;
    }
    log.rows.push_back(std::move(r));
  }
  std::vector<std::vector<Eigen::Vector3d>> per_triad(unit.size());
  for (const auto& r : log.rows)
    for (std::size_t k = 0; k < unit.size(); ++k) per_triad[k].push_back(r.readings[k]);
  detail::check_units(unit, per_triad, table.rows.front(), source, options);
  // Then each reading (after the units, whose error says more when the whole file is off).
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    for (std::size_t k = 0; k < unit.size(); ++k)
      detail::check_reading(log.rows[i].readings[k], unit[k].triad.kind, false, unit[k].triad.name, row,
                            unit[k].columns, source, options);
    for (std::size_t k = 0; k < coils.size(); ++k)
      detail::check_reading(log.rows[i].coil[k], TriadKind::Magnetometer, true, coils[k].name, row, coils[k], source,
                            options);
  }
  return log;
}

std::optional<double> median_time_utc(const SensorLog& log) {
  std::vector<double> times;
  for (const auto& row : log.rows)
    if (row.time_utc_s) times.push_back(*row.time_utc_s);
  return times.empty() ? std::nullopt : std::optional<double>(median(times));
}

SensorLog read_sensor_log(const std::filesystem::path& path, const ReadOptions& options) {
  return parse_sensor_log(csv::read_csv_text(path, csv::kMaxSensorLogBytes, options.stop), path.string(), options);
}

}  // namespace hddcal
