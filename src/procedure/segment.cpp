#include "hddcal/procedure/segment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/plausibility.hpp"
#include "hddcal/io/sample_log.hpp"

namespace hddcal {
namespace {

/// Histogram of log10 values for a streaming median in constant memory (0.005 decades).
class LogHistogram {
 public:
  void add(double v) {
    if (!(v > 0)) v = kLo;
    const auto b = static_cast<std::size_t>(std::clamp((std::log10(v) - kLog0) / kStep, 0.0, double(kBins - 1)));
    ++bins_[b], ++n_;
  }
  double median() const {
    std::size_t c = 0;
    for (std::size_t b = 0; b < kBins; ++b)
      if ((c += bins_[b]) * 2 >= n_) return std::pow(10.0, kLog0 + (static_cast<double>(b) + 0.5) * kStep);
    return 0.0;
  }
  std::size_t count() const { return n_; }

 private:
  static constexpr double kLog0 = -6.0, kStep = 0.005, kLo = 1e-6;
  static constexpr std::size_t kBins = 2800;  // 1e-6 … 1e8
  std::array<std::size_t, kBins> bins_{};
  std::size_t n_ = 0;
};

/// Sums over samples: per triad component Σ(x − ref) and Σ(x − ref)².
struct Block {
  std::size_t n = 0;
  std::vector<double> sum, sumsq;
  double t0 = 0, t1 = 0;
  std::size_t line0 = 0, line1 = 0;
  std::string marker;
  bool mixed = false;

  explicit Block(std::size_t comps = 0) : sum(comps, 0.0), sumsq(comps, 0.0) {}
  void add(const std::vector<double>& x, double t, std::size_t line, std::string_view m) {
    if (n == 0) t0 = t, line0 = line, marker = std::string(m);
    else if (m != marker) mixed = true;
    for (std::size_t c = 0; c < x.size(); ++c) sum[c] += x[c], sumsq[c] += x[c] * x[c];
    t1 = t, line1 = line, ++n;
  }
  void merge(const Block& b) {
    if (n == 0) t0 = b.t0, line0 = b.line0, marker = b.marker;
    for (std::size_t c = 0; c < sum.size(); ++c) sum[c] += b.sum[c], sumsq[c] += b.sumsq[c];
    t1 = b.t1, line1 = b.line1, n += b.n;
    mixed = mixed || b.mixed || b.marker != marker;
  }
  double mean(std::size_t c) const { return sum[c] / static_cast<double>(n); }
  double stddev(std::size_t c) const {
    if (n < 2) return 0.0;
    const double v = (sumsq[c] - sum[c] * sum[c] / static_cast<double>(n)) / static_cast<double>(n - 1);
    return std::sqrt(std::max(v, 0.0));
  }
};

struct Columns {
  std::size_t time = 0;
  std::vector<Triad> triads;
  std::vector<std::array<std::size_t, 3>> triad_columns;  ///< per triad its x, y, z columns
  std::optional<std::size_t> marker;
};

/// Streams the log once (io/sample_log.hpp; pass 1 checks every reading against its sensor's
/// range, after pass 0 checked the units), calling on_sample for every sample (its row, raw
/// readings and time) and on_block for every block of `window_s`.
template <class OnSample, class OnBlock>
void for_each_block(const std::filesystem::path& path, const SegmentOptions& o, int pass, Columns& cols,
                    std::vector<double>& ref, std::size_t& samples, double& t_first, double& t_last, OnSample on_sample,
                    OnBlock on_block) {
  const std::string source = path.string();
  std::error_code ec;
  const double size = std::max(1.0, static_cast<double>(std::filesystem::file_size(path, ec)));
  std::optional<Block> block;
  std::vector<double> x;
  std::optional<double> prev_t;
  std::size_t rows = 0;
  SampleLogOptions read;
  read.check_readings = pass == 1;
  read.read = o.read;
  stream_sample_log(
      path, read,
      [&](const SampleLogHeader& h) {
        cols.time = h.time;
        cols.triads = h.triads;
        cols.triad_columns = h.triad_columns;
        if (!o.marker_column.empty()) {
          cols.marker = h.column(o.marker_column);
          if (!cols.marker) throw InputError(source, h.line, 1, fmt::format("no marker column '{}'", o.marker_column));
        }
      },
      [&](SampleLogRow& sample) {
        const CsvRow& r = sample.row;
        const double t = sample.time_s;
        if (prev_t && !(t > *prev_t))
          throw InputError(source, r.line, r.positions[cols.time], fmt::format("time_s {} does not increase", t));
        prev_t = t;
        x.clear();
        for (const auto& v : sample.readings) x.insert(x.end(), v.data(), v.data() + 3);
        on_sample(r, x, t);
        if (ref.empty()) ref = x, t_first = t;
        for (std::size_t c = 0; c < x.size(); ++c) x[c] -= ref[c];
        if (block && t >= block->t0 + o.window_s) {
          on_block(*block);
          block.reset();
        }
        if (!block) block.emplace(x.size());
        block->add(x, t, r.line, cols.marker ? r.fields[*cols.marker] : std::string_view());
        ++samples, t_last = t;
        if (o.progress && ++rows % 65536 == 0 &&
            !o.progress((pass + static_cast<double>(sample.bytes) / size) / 2.0))
          throw Interrupted();
      });
  if (block) on_block(*block);
  if (samples == 0) throw InputError(source, 0, 0, "the log has no samples");
}

}  // namespace

std::vector<PlanEntry> parse_plan(const std::string& text) {
  std::vector<PlanEntry> plan;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find(',', pos);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(pos, end - pos);
    const auto colon = item.find(':');
    if (colon == std::string::npos) throw ArgumentError("plan: '" + item + "' is not ROTATION[/GROUP]:COUNT");
    std::string rot = item.substr(0, colon), group;
    if (const auto slash = rot.find('/'); slash != std::string::npos) group = rot.substr(slash + 1), rot = rot.substr(0, slash);
    PlanEntry e;
    if (const auto kind = step_kind_from_string(rot)) e.rotation = *kind;
    else throw ArgumentError("plan: rotation '" + rot + "' is not roll, azimuth or static");
    e.group = group;
    try {
      std::size_t used = 0;
      e.count = std::stoi(item.substr(colon + 1), &used);
      if (used != item.size() - colon - 1 || e.count < 1) throw std::invalid_argument("count");
    } catch (const std::exception&) {
      throw ArgumentError("plan: '" + item + "' needs a positive count");
    }
    plan.push_back(e);
    pos = end + 1;
  }
  return plan;
}

namespace {

/// Fewest samples a window must hold for its spread to mean anything (10 Hz at 0.5 s).
constexpr double kMinWindowSamples = 5.0;

/// The state both passes share: the columns, the reference the samples are taken relative to,
/// and the sample count and time span.
struct LogScan {
  Columns cols;
  std::vector<double> ref;
  std::size_t samples = 0;
  double t_first = 0, t_last = 0;
};

/// The largest gap between two samples taken as part of one log: beyond both this (s) and
/// kMaxGapSamples sampling intervals a log is two logs, or its clock jumped.
constexpr double kMaxGapS = 60.0, kMaxGapSamples = 1000.0;

/// Pass 1: the noise per triad, as the median over blocks of the largest component spread;
/// the median magnitude per triad (the unit check of the readers, with the unit a wrong one
/// looks like) and the largest gap between samples.
void estimate_noise(const std::filesystem::path& path, const SegmentOptions& o, LogScan& scan, Segmentation& seg) {
  const std::string source = path.string();
  std::vector<LogHistogram> hist, magnitude;
  LogHistogram steps;
  std::optional<double> prev_t;
  double gap = 0.0;
  std::size_t gap_line = 0, first_line = 0, first_time_col = 1;
  std::vector<std::size_t> first_cols;
  for_each_block(
      path, o, 0, scan.cols, scan.ref, scan.samples, scan.t_first, scan.t_last,
      [&](const CsvRow& r, const std::vector<double>& x, double t) {
        if (magnitude.empty()) {
          magnitude.resize(scan.cols.triads.size());
          first_line = r.line;
          first_time_col = r.positions[scan.cols.time];
          for (const auto& c : scan.cols.triad_columns) first_cols.push_back(r.positions[c[0]]);
        }
        for (std::size_t k = 0; k < magnitude.size(); ++k)
          magnitude[k].add(Eigen::Vector3d(x[3 * k], x[3 * k + 1], x[3 * k + 2]).stableNorm());
        if (prev_t) {
          steps.add(t - *prev_t);
          if (t - *prev_t > gap) gap = t - *prev_t, gap_line = r.line;
        }
        prev_t = t;
      },
      [&](const Block& b) {
        if (b.n < 2) return;
        if (hist.empty()) hist.resize(scan.cols.triads.size());
        for (std::size_t k = 0; k < scan.cols.triads.size(); ++k)
          hist[k].add(std::max({b.stddev(3 * k), b.stddev(3 * k + 1), b.stddev(3 * k + 2)}));
      });
  seg.triads = scan.cols.triads;
  for (std::size_t k = 0; k < magnitude.size(); ++k)
    if (const std::string why = implausible_median(magnitude[k].median(), seg.triads[k], "samples", o.read); !why.empty())
      throw InputError(source, first_line, first_cols[k], why);
  if (steps.count() > 0 && gap > kMaxGapS && gap > kMaxGapSamples * steps.median())
    throw InputError(source, gap_line, first_time_col,
                     fmt::format("time_s jumps by {:.4g} s here, where the samples come every {:.3g} s: a clock jump "
                                 "or two logs in one",
                                 gap, steps.median()));
  if (hist.empty()) throw InputError(source, 0, 0, "the log is shorter than one window: no noise estimate");
  for (const auto& h : hist) seg.noise.push_back(h.median());
  seg.samples = scan.samples;
  seg.rate_hz = scan.t_last > scan.t_first ? static_cast<double>(scan.samples - 1) / (scan.t_last - scan.t_first) : 0.0;
}

/// Pass 2: the static intervals, runs of quiet blocks less a guard block at each end.
class IntervalFinder {
 public:
  IntervalFinder(const SegmentOptions& o, const LogScan& scan, Segmentation& seg)
      : o_(o), scan_(scan), seg_(seg), nt_(scan.cols.triads.size()), run_(3 * nt_), interval_(3 * nt_) {}

  void add(const Block& b) {
    const bool new_mark = !b.marker.empty() && b.marker != last_marker_;
    last_marker_ = b.marker;
    if (!quiet(b)) {
      close();
    } else if (continues(b)) {
      if (pending_) interval_.merge(*pending_);
      pending_ = b;
    } else {
      close();  // a new run; its first block is the guard, left out of the interval
    }
    if (new_mark) marked_.push_back({b.marker, b.line0, false});
    if (quiet(b)) run_.merge(b);
  }

  /// With a marker column: a marked stretch of the log that gave no static interval (the
  /// unit never settled there, or the stretch is shorter than the guards and min_duration).
  void check_marked(const std::string& source) const {
    for (const auto& m : marked_)
      if (!m.found)
        throw InputError(source, m.line, 0,
                         fmt::format("the samples marked '{}' from this line give no static interval (not settled, or "
                                     "shorter than {} s plus two {} s guard windows)",
                                     excerpt(m.marker), o_.min_duration_s, o_.window_s));
  }

  /// Ends the current run, keeping its interval when long enough.
  void close() {
    if (interval_.n >= 2 && interval_.t1 - interval_.t0 >= o_.min_duration_s) {
      StaticInterval s;
      s.t_start_s = interval_.t0, s.t_end_s = interval_.t1, s.samples = interval_.n;
      s.first_line = interval_.line0, s.last_line = interval_.line1, s.marker = interval_.marker;
      for (std::size_t k = 0; k < nt_; ++k) {
        Eigen::Vector3d m, sd;
        for (int a = 0; a < 3; ++a) {
          const std::size_t c = 3 * k + static_cast<std::size_t>(a);
          m[a] = interval_.mean(c) + scan_.ref[c], sd[a] = interval_.stddev(c);
        }
        s.mean.push_back(m), s.stddev.push_back(sd);
      }
      seg_.intervals.push_back(std::move(s));
      if (!marked_.empty()) marked_.back().found = true;
    }
    interval_ = Block(3 * nt_), run_ = Block(3 * nt_);
    pending_.reset();
  }

 private:
  bool quiet(const Block& b) const {
    if (b.n < 2 || b.mixed || (scan_.cols.marker && b.marker.empty())) return false;
    for (std::size_t k = 0; k < nt_; ++k)
      for (int a = 0; a < 3; ++a)
        if (b.stddev(3 * k + static_cast<std::size_t>(a)) > o_.quiet_factor * seg_.noise[k]) return false;
    return true;
  }
  // A quiet block continues the run when its mean agrees with the run's within jump_sigma σ
  // of the difference (sample noise σ_s: σ_s √(1/n_block + 1/n_run)).
  bool continues(const Block& b) const {
    if (run_.n == 0 || b.marker != run_.marker) return false;
    const double scale = std::sqrt(1.0 / static_cast<double>(b.n) + 1.0 / static_cast<double>(run_.n));
    for (std::size_t k = 0; k < nt_; ++k)
      for (int a = 0; a < 3; ++a) {
        const std::size_t c = 3 * k + static_cast<std::size_t>(a);
        if (std::abs(b.mean(c) - run_.mean(c)) > o_.jump_sigma * seg_.noise[k] * scale) return false;
      }
    return true;
  }

  const SegmentOptions& o_;
  const LogScan& scan_;
  Segmentation& seg_;
  std::size_t nt_;
  Block run_, interval_;
  std::optional<Block> pending_;
  struct Marked {
    std::string marker;
    std::size_t line;
    bool found;
  };
  std::vector<Marked> marked_;
  std::string last_marker_;
};

Step step_of(const StaticInterval& s) {
  Step st;
  st.time_s = 0.5 * (s.t_start_s + s.t_end_s);
  st.readings = s.mean;
  st.line = s.first_line;
  return st;
}

/// Labels the intervals in order by the plan (its counts must add up to the intervals).
void label_by_plan(Segmentation& seg, const std::vector<PlanEntry>& plan, const std::string& source) {
  int total = 0;
  for (const auto& e : plan) total += e.count;
  if (total != static_cast<int>(seg.intervals.size())) {
    // One line: the first and the last interval, not every one.
    const auto& iv = seg.intervals;
    const std::string where =
        iv.empty() ? std::string("none")
                   : fmt::format("{:.1f}–{:.1f} s … {:.1f}–{:.1f} s", iv.front().t_start_s, iv.front().t_end_s,
                                 iv.back().t_start_s, iv.back().t_end_s);
    throw InputError(source, 0, 0,
                     fmt::format("found {} static intervals, the plan has {} steps (from {})", iv.size(), total, where));
  }
  std::size_t i = 0;
  for (const auto& e : plan)
    for (int s = 0; s < e.count; ++s, ++i) {
      Step st = step_of(seg.intervals[i]);
      st.rotation = e.rotation, st.group = e.group, st.index = s;
      if (e.rotation != StepKind::Static) st.nominal_deg = 360.0 * s / e.count;
      seg.recording.steps.push_back(std::move(st));
    }
}

/// Labels each interval by its marker text, "rotation[/group]".
void label_by_marker(Segmentation& seg, const std::string& source) {
  std::map<std::pair<int, std::string>, int> counter;
  for (const auto& iv : seg.intervals) {
    Step st = step_of(iv);
    const auto slash = iv.marker.find('/');
    st.group = slash == std::string::npos ? "" : iv.marker.substr(slash + 1);
    if (const auto kind = step_kind_from_string(iv.marker.substr(0, slash))) st.rotation = *kind;
    else throw InputError(source, iv.first_line, 0, fmt::format("marker '{}' is not roll, azimuth or static[/GROUP]", iv.marker));
    st.index = counter[{static_cast<int>(st.rotation), st.group}]++;
    seg.recording.steps.push_back(std::move(st));
  }
}

}  // namespace

void SegmentOptions::validate() const {
  for (double v : {window_s, quiet_factor, jump_sigma})
    if (!(v > 0) || !std::isfinite(v)) throw ArgumentError("segment: window, quiet factor and jump σ must be positive");
  if (!(min_duration_s >= 0) || !std::isfinite(min_duration_s))
    throw ArgumentError("segment: the shortest interval must be ≥ 0 s");
  if (plan.empty() && marker_column.empty())
    throw ArgumentError("segment: give a plan or a marker column to label the intervals");
  for (const auto& p : plan)
    if (p.count < 1) throw ArgumentError("segment: every rotation of the plan needs at least one step");
  read.validate();
}

Segmentation segment_log(const std::filesystem::path& path, const SegmentOptions& o) {
  o.validate();
  const std::string source = path.string();
  LogScan scan;
  Segmentation seg;
  estimate_noise(path, o, scan, seg);
  if (seg.rate_hz * o.window_s < kMinWindowSamples)
    throw InputError(source, 0, 0,
                     fmt::format("the log is sampled at {:.3g} Hz: a {} s window holds fewer than {} samples (segment "
                                 "needs {:.3g} Hz or more, or a longer window length)",
                                 seg.rate_hz, o.window_s, kMinWindowSamples, kMinWindowSamples / o.window_s));
  scan.samples = 0;
  IntervalFinder finder(o, scan, seg);
  // Pass 2 checks every sample as the readers do (after the units, whose error says more).
  for_each_block(
      path, o, 1, scan.cols, scan.ref, scan.samples, scan.t_first, scan.t_last,
      [](const CsvRow&, const std::vector<double>&, double) {},
      [&](const Block& b) { finder.add(b); });
  finder.close();
  if (scan.cols.marker) finder.check_marked(source);
  seg.recording.source = source;
  seg.recording.triads = seg.triads;
  if (!o.plan.empty()) label_by_plan(seg, o.plan, source);
  else if (scan.cols.marker) label_by_marker(seg, source);
  seg.recording.sort_steps();
  return seg;
}

}  // namespace hddcal
