#include "hddcal/io/tracking_log.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/statistics.hpp"
#include "hddcal/io/sample_log.hpp"
#include "io/csv.hpp"
#include "io/plausibility.hpp"

namespace hddcal {
namespace {

/// Lines searched for the header.
constexpr std::size_t kHeaderSearchLines = 1000;

struct LogColumns {
  std::optional<std::size_t> epoch, coil_state, temperature, md;
  std::vector<std::size_t> moment;
  std::vector<Triad> triads;
};

}  // namespace

bool is_tracking_log(const std::filesystem::path& path) {
  // Nothing is read before the file-type and size checks; then at most the header's lines,
  // each within the line limit (a longer one is refused here, by name).
  csv::LineParser parser(path.string());
  csv::Row row;
  bool unreadable = false;
  csv::read_lines(path, csv::kMaxStreamedBytes, kHeaderSearchLines, [&](std::string_view line, std::size_t n) {
    try {
      parser.feed(line, n, row);
    } catch (const InputError&) {
      if (line.size() > csv::kMaxLineBytes + 1) throw;
      unreadable = true;  // the reader that follows names the problem
    }
    return !unreadable && !parser.has_header();
  });
  if (unreadable) return false;
  if (!parser.has_header()) return false;
  const auto& names = parser.header().names;
  const bool coils = std::any_of(names.begin(), names.end(), [](const std::string& n) {
    return n.starts_with("coil") && n.size() > 4 && std::isdigit(static_cast<unsigned char>(n[4]));
  });
  return std::find(names.begin(), names.end(), "time_s") != names.end() && !coils;
}

/// The median unit check of the readers, per epoch (a log in µT or m/s² is named as such).
static void check_epoch_units(const EpochSamples& e, const std::vector<Triad>& triads, const std::string& source,
                              const ReadOptions& o) {
  for (std::size_t k = 0; k < triads.size(); ++k) {
    std::vector<double> norms;
    for (const auto& s : e.readings) norms.push_back(s[k].norm());
    const double med = median(norms);
    const bool acc = triads[k].kind == TriadKind::Accelerometer;
    const double lo = acc ? o.min_gravity_mg : o.min_field_nT, hi = acc ? o.max_gravity_mg : o.max_field_nT;
    if (med < lo || med > hi)
      throw InputError(source, e.first_line, 0,
                       fmt::format("epoch {}: {} '{}' has a median magnitude of {:.4g}, expected {} to {} {}",
                                   csv::excerpt(e.epoch), acc ? "accelerometer" : "magnetometer",
                                   triads[k].name, med, lo, hi, triads[k].unit()));
  }
}

namespace {

/// The reader's state over one log: its columns, the epoch being gathered, the epochs seen.
class TrackingLogReader {
 public:
  using HeaderCallback = std::function<void(const std::vector<Triad>&, bool)>;
  using EpochCallback = std::function<void(const EpochSamples&)>;
  TrackingLogReader(std::string source, double window_s, const ReadOptions& options, const HeaderCallback& on_header,
                    const EpochCallback& on_epoch)
      : source_(std::move(source)), window_s_(window_s), options_(options), on_header_(on_header), on_epoch_(on_epoch) {}

  void header(const SampleLogHeader& h) {
    cols_.epoch = h.column("epoch");
    cols_.coil_state = h.column("coil_state");
    cols_.temperature = h.column("temperature_c");
    cols_.md = h.column("md_m");
    for (const char* m : {"coil_m_n", "coil_m_e", "coil_m_d"})
      if (const auto c = h.column(m)) cols_.moment.push_back(*c);
    if (!cols_.moment.empty() && cols_.moment.size() != 3)
      throw InputError(source_, h.line, 1, "the coil moment needs all of 'coil_m_n', 'coil_m_e', 'coil_m_d'");
    if (!cols_.epoch && !(window_s_ > 0))
      throw InputError(source_, h.line, 1, "no epoch column: give a window length to cut the log into epochs");
    cols_.triads = h.triads;
    time_column_ = h.time;
    on_header_(h.triads, cols_.coil_state.has_value());
  }

  void row(SampleLogRow& sample) {
    const csv::Row& r = sample.row;
    const double t = sample.time_s;
    const std::string epoch = epoch_of(r, t);
    if (epoch != current_.epoch || current_.time_s.empty()) start_epoch(epoch, r);
    if (prev_t_ && !(t > *prev_t_))
      throw InputError(source_, r.line, r.positions[time_column_], fmt::format("time_s {} does not increase", t));
    prev_t_ = t;
    current_.time_s.push_back(t);
    current_.readings.push_back(std::move(sample.readings));
    if (cols_.coil_state) current_.coil_state.push_back(coil_state_of(r));
    if (cols_.temperature && !r.fields[*cols_.temperature].empty()) {
      temperature_sum_ += csv::parse_temperature(r.fields[*cols_.temperature], source_, r.line, r.positions[*cols_.temperature]);
      ++temperature_count_;
    }
    if (cols_.md) {
      const std::size_t c = *cols_.md;
      const double md = csv::parse_md(r.fields[c], source_, r.line, r.positions[c]);
      if (current_.md_m && *current_.md_m != md)
        throw InputError(source_, r.line, r.positions[c],
                         fmt::format("md_m {} within epoch '{}', which began at md {:g} m: the unit stands still "
                                     "while it records an epoch",
                                     csv::excerpt(r.fields[c]), csv::excerpt(current_.epoch), *current_.md_m));
      current_.md_m = md;
    }
    if (!cols_.moment.empty()) {
      // Every row's moment is checked; the epoch takes its first sample's.
      const Eigen::Vector3d m = moment_of(r);
      if (!current_.moment_N) current_.moment_N = m;
    }
  }

  void flush() {
    if (current_.time_s.empty()) return;
    check_epoch_units(current_, cols_.triads, source_, options_);
    if (temperature_count_ > 0) current_.temperature_c = temperature_sum_ / static_cast<double>(temperature_count_);
    temperature_sum_ = 0.0, temperature_count_ = 0;
    on_epoch_(current_);
    seen_.push_back(current_.epoch);
    current_ = EpochSamples{};
  }

  bool no_samples() const { return seen_.empty(); }

 private:
  std::string epoch_of(const csv::Row& r, double t) {
    if (cols_.epoch) {
      detail::check_identifier(r.fields[*cols_.epoch], r, *cols_.epoch, "epoch", source_);
      return std::string(r.fields[*cols_.epoch]);
    }
    if (!window_start_ || t >= *window_start_ + window_s_) window_start_ = t, ++windows_;
    return std::to_string(windows_ - 1);
  }

  void start_epoch(const std::string& epoch, const csv::Row& r) {
    flush();
    if (std::find(seen_.begin(), seen_.end(), epoch) != seen_.end())
      throw InputError(source_, r.line, cols_.epoch ? r.positions[*cols_.epoch] : 1,
                       fmt::format("epoch '{}' appears again after other epochs", csv::excerpt(epoch)));
    current_.epoch = epoch;
    current_.first_line = r.line;
    prev_t_.reset();
  }

  int coil_state_of(const csv::Row& r) const {
    const std::size_t c = *cols_.coil_state;
    const double s = csv::parse_number(r.fields[c], source_, r.line, r.positions[c], "coil_state");
    if (s != -1.0 && s != 0.0 && s != 1.0) throw InputError(source_, r.line, r.positions[c], "coil_state must be -1, 0 or 1");
    return static_cast<int>(s);
  }

  Eigen::Vector3d moment_of(const csv::Row& r) const {
    Eigen::Vector3d m;
    for (std::size_t a = 0; a < 3; ++a)
      m[static_cast<Eigen::Index>(a)] =
          csv::parse_number(r.fields[cols_.moment[a]], source_, r.line, r.positions[cols_.moment[a]], "coil moment");
    detail::check_moment(m, r, cols_.moment.data(), source_, options_);
    return m;
  }

  std::string source_;
  double window_s_;
  const ReadOptions& options_;
  const HeaderCallback& on_header_;
  const EpochCallback& on_epoch_;
  LogColumns cols_;
  std::size_t time_column_ = 0;
  EpochSamples current_;
  std::optional<double> prev_t_, window_start_;
  double temperature_sum_ = 0.0;
  std::size_t temperature_count_ = 0;
  std::size_t windows_ = 0;
  std::vector<std::string> seen_;
};

}  // namespace

void read_tracking_log(const std::filesystem::path& path, double window_s,
                       const std::function<void(const std::vector<Triad>&, bool)>& on_header,
                       const std::function<void(const EpochSamples&)>& on_epoch, const ReadOptions& options) {
  TrackingLogReader reader(path.string(), window_s, options, on_header, on_epoch);
  SampleLogOptions read;
  read.kind = "a tracking log";
  read.read = options;
  stream_sample_log(
      path, read, [&](const SampleLogHeader& h) { reader.header(h); }, [&](SampleLogRow& r) { reader.row(r); });
  reader.flush();
  if (reader.no_samples()) throw InputError(path.string(), 0, 0, "the log has no samples");
}

}  // namespace hddcal
