#include "hddcal/io/sample_log.hpp"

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

}  // namespace hddcal
