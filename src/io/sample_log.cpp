#include "hddcal/io/sample_log.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "hddcal/core/errors.hpp"
#include "io/csv.hpp"
#include "io/plausibility.hpp"

namespace hddcal {

std::optional<std::size_t> SampleLogHeader::column(std::string_view name) const {
  const auto it = std::find(names.begin(), names.end(), csv::lower(name));
  if (it == names.end()) return std::nullopt;
  return static_cast<std::size_t>(it - names.begin());
}

void SampleLogOptions::validate() const {
  read.validate();
  if (kind.empty()) throw ArgumentError("sample log: its kind names it in errors, and must not be empty");
}

void stream_sample_log(const std::filesystem::path& path, const SampleLogOptions& options,
                       const std::function<void(const SampleLogHeader&)>& on_header,
                       const std::function<void(SampleLogRow&)>& on_sample) {
  options.validate();
  const std::string source = path.string();
  SampleLogHeader header;
  std::vector<csv::UnitTriad> triads;
  std::vector<std::string> reading_names;  // acc_x, acc_y, …: the columns named in errors
  csv::stream_rows(
      path,
      [&](const csv::Header& h) {
        header.line = h.line;
        header.names = h.names;
        const auto t = header.column("time_s");
        if (!t) throw InputError(source, h.line, 1, options.kind + " needs a time_s column (seconds)");
        header.time = *t;
        triads = csv::find_unit_triads(h, source);
        for (const auto& u : triads) {
          header.triads.push_back(u.triad);
          header.triad_columns.push_back({u.columns.col[0], u.columns.col[1], u.columns.col[2]});
          for (const char* axis : {"_x", "_y", "_z"}) reading_names.push_back(u.triad.name + axis);
        }
        on_header(header);
      },
      [&](const csv::Row& r, std::uint64_t bytes) {
        SampleLogRow sample{r, csv::parse_number(r.fields[header.time], source, r.line, r.positions[header.time], "time_s"),
                            {}, bytes};
        sample.readings.reserve(triads.size());
        for (std::size_t k = 0; k < triads.size(); ++k) {
          Eigen::Vector3d v;
          for (int a = 0; a < 3; ++a) {
            const std::size_t c = triads[k].columns.col[a];
            v[a] = csv::parse_number(r.fields[c], source, r.line, r.positions[c],
                                     reading_names[3 * k + static_cast<std::size_t>(a)].c_str());
          }
          if (options.check_readings)
            detail::check_reading(v, triads[k].triad.kind, false, triads[k].triad.name, r, triads[k].columns, source,
                                  options.read);
          sample.readings.push_back(v);
        }
        on_sample(sample);
      },
      csv::kMaxStreamedBytes, options.read.stop);
}

SampleLogWriter::SampleLogWriter(Columns columns) : c_(std::move(columns)) {
  if (c_.triads.empty()) throw ArgumentError("sample log writer: no triads");
  for (const auto& t : c_.triads)
    if (t.empty() || t.find_first_of(",\"\r\n ") != std::string::npos)
      throw ArgumentError(fmt::format("sample log writer: '{}' is not a triad name", t));
  if (!c_.id.empty() && c_.id != "label" && c_.id != "epoch")
    throw ArgumentError(fmt::format("sample log writer: the text column is label or epoch, not '{}'", c_.id));
  for (int d : {c_.time_decimals, c_.reading_decimals, c_.moment_decimals})
    if (d < 0 || d > 17) throw ArgumentError(fmt::format("sample log writer: {} decimals, not within 0…17", d));
}

void SampleLogWriter::header(std::string& out) const {
  out += "time_s";
  if (!c_.id.empty()) out += "," + c_.id;
  for (const auto& t : c_.triads) out += fmt::format(",{0}_x,{0}_y,{0}_z", t);
  if (c_.coil_state) out += ",coil_state";
  if (c_.coil_moment) out += ",coil_m_n,coil_m_e,coil_m_d";
  if (c_.md) out += ",md_m";
  out += "\n";
}

void SampleLogWriter::row(std::string& out, double time_s, std::string_view id,
                          const std::vector<Eigen::Vector3d>& readings, int coil_state,
                          const Eigen::Vector3d& moment_N, double md_m) const {
  if (readings.size() != c_.triads.size())
    throw ArgumentError(fmt::format("sample log writer: {} readings for {} triads", readings.size(), c_.triads.size()));
  out += fmt::format("{:.{}f}", time_s, c_.time_decimals);
  if (!c_.id.empty()) out.append(1, ',').append(csv_field(id));
  for (const auto& m : readings)
    out += fmt::format(",{:.{}f},{:.{}f},{:.{}f}", m[0], c_.reading_decimals, m[1], c_.reading_decimals, m[2],
                       c_.reading_decimals);
  if (c_.coil_state) out += fmt::format(",{}", coil_state);
  if (c_.coil_moment)
    out += fmt::format(",{:.{}f},{:.{}f},{:.{}f}", moment_N[0], c_.moment_decimals, moment_N[1], c_.moment_decimals,
                       moment_N[2], c_.moment_decimals);
  if (c_.md) out += fmt::format(",{}", md_m);  // the shortest text that reads back as the same md
  out += "\n";
}

}  // namespace hddcal
