#include "hddcal/job/live_job.hpp"

#include <fmt/format.h>
#include <stdlib.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <future>
#include <sstream>
#include <system_error>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/as_built_csv.hpp"
#include "hddcal/io/atomic_output.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"

namespace hddcal {

namespace detail {

/// What a state was made from, to tell whether the next snapshot only grew from it.
struct LiveRunInputs {
  std::string rest;                ///< JOB.json but its coils and what only the screen reads; every other file's stamp
  std::string stations;            ///< the stations' complete text
  std::vector<std::string> coils;  ///< per coil of the run: its entry and its log's stamp
  bool same_as(const LiveRunInputs& o) const { return rest == o.rest && stations == o.stations && coils == o.coils; }
  /// Whether `next` is this with rows appended to the stations and coils to the list.
  bool grown_into(const LiveRunInputs& next) const {
    return rest == next.rest && next.stations.size() >= stations.size() &&
           next.stations.compare(0, stations.size(), stations) == 0 && next.coils.size() >= coils.size() &&
           std::equal(coils.begin(), coils.end(), next.coils.begin());
  }
};

}  // namespace detail

using RunInputs = detail::LiveRunInputs;

namespace {

using Vec3 = Eigen::Vector3d;

double now_utc_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

/// A file's size and time, or "absent".
std::string stamp(const std::filesystem::path& p) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(p, ec);
  if (ec) return p.string() + ":absent;";
  const auto time = std::filesystem::last_write_time(p, ec);
  return fmt::format("{}:{}:{};", p.string(), size, ec ? 0 : time.time_since_epoch().count());
}

/// The file's text up to its last complete line (a row still being written waits for the rest).
std::string complete_lines(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), 0, 0, "cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  const auto last = text.rfind('\n');
  text.resize(last == std::string::npos ? 0 : last + 1);
  return text;
}

/// The md (m) of a stations recording's last row (its `md_m` column), where it has one: the
/// coils beyond it are not reached yet.
std::optional<double> last_md(const std::string& text) {
  const auto first_end = text.find('\n');
  if (first_end == std::string::npos) return std::nullopt;
  std::vector<std::string> head;
  std::stringstream h(text.substr(0, first_end));
  for (std::string c; std::getline(h, c, ',');) head.push_back(c);
  const auto col = std::find_if(head.begin(), head.end(), [](std::string c) {
    while (!c.empty() && (c.back() == '\r' || c.back() == ' ')) c.pop_back();
    return c == "md_m";
  });
  if (col == head.end()) return std::nullopt;
  std::size_t end = text.size();
  while (end > first_end + 1 && (text[end - 1] == '\n' || text[end - 1] == '\r')) --end;
  const std::size_t start = text.rfind('\n', end - 1);
  if (start == std::string::npos || start < first_end) return std::nullopt;
  std::stringstream row(text.substr(start + 1, end - start - 1));
  std::string cell;
  for (std::ptrdiff_t i = 0; i <= col - head.begin(); ++i)
    if (!std::getline(row, cell, ',')) return std::nullopt;
  char* tail = nullptr;
  const double md = std::strtod(cell.c_str(), &tail);
  return tail != cell.c_str() && std::isfinite(md) ? std::optional<double>(md) : std::nullopt;
}

/// The bore continued from `p` along `t` for `length` at the turn `rate` (rad/m) about `axis`:
/// the arc's end (minimum curvature) and direction there.
std::pair<Vec3, Vec3> continued(const Vec3& p, const Vec3& t, const Vec3& axis, double rate, double length) {
  const double angle = rate * length;
  if (!(std::abs(angle) > 1e-9)) return {p + length * t, t};
  const Vec3 end = Eigen::AngleAxisd(angle, axis) * t;
  const double rf = 2.0 / angle * std::tan(angle / 2.0);
  return {p + length / 2.0 * (t + end) * rf, end};
}

PlanOffset against_plan(const BorePath& path, const Vec3& x, const Eigen::Matrix3d& cov, double md) {
  PlanOffset o;
  o.position_N = x, o.md_m = md;
  if (path.plan_stations.size() < 2) return o;
  const PlanDeviation d = deviation_from_plan(path.plan_stations, path.plan_N, x, cov);
  o.plan_md_m = d.plan_md_m, o.right_m = d.right_m, o.high_m = d.high_m;
  o.band_right_m = 1.959964 * d.sigma_right_m, o.band_high_m = 1.959964 * d.sigma_high_m;
  return o;
}

/// Every utility's least SF against the bore, from the survey's own uncertainty.
std::vector<SteerPicture::Utility> utilities_of(const JobResult& r, const LiveJobOptions& o) {
  std::vector<SteerPicture::Utility> out;
  for (const JobUtility& u : r.job.utilities) {
    AsBuiltLine line = read_as_built(u.line, u.sigma_m);
    line.name = u.name;
    const WellSeparation w = separate_from_line(r.stations, r.model, r.job.tie_on, r.reference, line, o.separation);
    if (w.rows.empty()) continue;
    const auto least = std::min_element(w.rows.begin(), w.rows.end(), [](const SeparationRow& a, const SeparationRow& b) {
      return a.separation_factor < b.separation_factor;
    });
    out.push_back({u.name, least->separation_factor, least->md_m, least->distance_m, least->level, least->direction});
  }
  return out;
}

}  // namespace

void LiveJobOptions::validate() const {
  job.validate();
  if (!(bit_offset_m >= 0 && bit_offset_m <= 100)) throw ArgumentError("the sensor-to-bit distance lies in 0…100 m");
  if (!(rod_length_m > 0 && rod_length_m <= 100)) throw ArgumentError("a rod's length lies in (0, 100] m");
  if (!(rejoin_m > 0 && rejoin_m <= 1000)) throw ArgumentError("the rejoin distance lies in (0, 1000] m");
  separation.validate();
}

SteerPicture steer_picture(const JobResult& r, const LiveJobOptions& o) {
  SteerPicture s;
  const std::vector<BoreStation>& st = r.stations;
  const auto& pos = r.path.position_N();
  const auto& cov = r.path.covariance_N();
  if (st.empty()) return s;
  const std::size_t k = st.size() - 1;
  s.md_m = st[k].md_m;
  s.has_plan = r.path.plan_stations.size() >= 2;
  const Vec3 t = bore_tangent(st[k].inclination_rad, st[k].azimuth_rad);
  // The last course's turn, continued: its rate (rad/m) and axis.
  Vec3 axis = Vec3::UnitZ();
  double rate = 0.0;
  if (k > 0 && st[k].md_m > st[k - 1].md_m) {
    const Vec3 t0 = bore_tangent(st[k - 1].inclination_rad, st[k - 1].azimuth_rad);
    const Vec3 c = t0.cross(t);
    if (c.norm() > 1e-12) {
      axis = c.normalized();
      rate = std::atan2(c.norm(), t0.dot(t)) / (st[k].md_m - st[k - 1].md_m);
    }
  }
  s.curvature_deg_per_30m = rad2deg(rate) * 30.0;
  s.sensor = against_plan(r.path, pos[k], cov[k], s.md_m);
  const auto [bit, t_bit] = continued(pos[k], t, axis, rate, o.bit_offset_m);
  s.bit = against_plan(r.path, bit, cov[k], s.md_m + o.bit_offset_m);
  const Vec3 ahead = continued(bit, t_bit, axis, rate, o.rod_length_m).first;
  s.ahead = against_plan(r.path, ahead, cov[k], s.md_m + o.bit_offset_m + o.rod_length_m);
  if (s.has_plan) {
    const double md = std::min(s.bit.plan_md_m + o.rejoin_m, r.path.plan_stations.back().md_m);
    const Vec3 target = point_at_md(r.path.plan_stations, r.path.plan_N, md).position_N;
    const Vec3 right = bore_right(std::atan2(t_bit.y(), t_bit.x())), up = right.cross(t_bit);
    s.steer = constant_turn(t_bit, right, up, target - bit);
    s.rods = static_cast<int>(std::ceil(s.steer.length_m / o.rod_length_m - 1e-9));
  }
  s.utilities = utilities_of(r, o);
  return s;
}

/// The private copy of the job's inputs each run reads, and what is kept between runs.
struct LiveJob::Snapshot {
  std::filesystem::path dir;
  std::string fingerprint;
  std::string procedure_stamp;          ///< the procedure calibrated, while it is unchanged
  std::filesystem::path calibration;    ///< its calibration, kept
  std::vector<std::string> coil_copies; ///< per coil of the job: the stamp of its log copied, "" none
  RunInputs state;                      ///< what the state was made from
  std::size_t run_rows = 0, run_fixes = 0;  ///< the last run's (or refit's) stations and fixes
  // The refit running in the background, on inputs of its own.
  std::atomic<bool> cancel{false};
  std::future<JobResult> refit;
  RunInputs refit_inputs;
  std::size_t refit_failed_rows = 0;  ///< a refit failed at this many rows: the next waits for more
  ~Snapshot() {
    cancel = true;
    if (refit.valid()) try {
        refit.get();
      } catch (...) {  // its outcome is nobody's now
      }
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};

LiveJob::LiveJob(std::filesystem::path job_file, LiveJobOptions options)
    : job_file_(std::move(job_file)), options_(std::move(options)), snapshot_(std::make_unique<Snapshot>()) {
  options_.validate();
  std::string dir = (std::filesystem::temp_directory_path() / "hddcal-live-XXXXXX").string();
  if (!mkdtemp(dir.data())) throw Error(fmt::format("{}: cannot make a folder for the job's snapshots", dir));
  snapshot_->dir = dir;
}

LiveJob::~LiveJob() = default;

namespace {

/// The stamps of the files a run reads besides the job's own, its stations and its coils'.
std::string other_files_stamp(const JobSpec& spec) {
  std::string f = stamp(spec.procedure) + stamp(spec.calibration) + stamp(spec.plan) + stamp(spec.thermal) +
                  stamp(spec.reference) + stamp(spec.bha) + stamp(spec.model);
  if (spec.reference_shots) f += stamp(spec.reference_shots->shots);
  for (const auto& b : spec.base_station) f += stamp(b);
  return f;
}

/// Every file the job reads, stamped: what changes when the crew adds to the job.
std::string fingerprint_of(const std::filesystem::path& job_file, const JobSpec& spec) {
  std::string f = stamp(job_file) + stamp(spec.stations) + other_files_stamp(spec);
  for (const auto& c : spec.coils) f += stamp(c.log);
  for (const auto& u : spec.utilities) f += stamp(u.line);
  return f;
}

/// What a run reads but the stations and the coils: JOB.json's other keys (not the utilities
/// and the as-built, which only the screen reads) and every other file's stamp.
std::string rest_of(const JobSpec& spec, const std::filesystem::path& folder) {
  JobSpec rest = spec;
  rest.coils.clear(), rest.utilities.clear(), rest.as_built.reset();
  return job_spec_to_json(rest, folder) + other_files_stamp(spec);
}

std::string coil_key(const JobCoil& c, const std::string& log_stamp) {
  return fmt::format("{:.17g};{:.17g},{:.17g},{:.17g};{:.17g};{:.17g},{:.17g},{:.17g};{:.17g};{}", c.md_m, c.position_N.x(),
                     c.position_N.y(), c.position_N.z(), c.position_sigma_m, c.moment_N.x(), c.moment_N.y(), c.moment_N.z(),
                     c.frequency_hz.value_or(-1.0), log_stamp);
}

/// The message with the snapshot's folder named as the job's own.
std::string as_the_jobs(std::string what, const std::filesystem::path& snapshot, const JobSpec& spec) {
  const auto swap = [&](const std::filesystem::path& copy, const std::filesystem::path& original) {
    const std::string c = copy.string();
    for (std::size_t at = what.find(c); at != std::string::npos; at = what.find(c, at + 1)) what.replace(at, c.size(), original.string());
  };
  swap(snapshot / "refit-stations.csv", spec.stations);
  swap(snapshot / "stations.csv", spec.stations);
  for (std::size_t i = 0; i < spec.coils.size(); ++i) swap(snapshot / fmt::format("coil-{}.csv", i), spec.coils[i].log);
  return what;
}

/// The job's options for a refit: stopped by the live job's own flag.
JobOptions refit_options(JobOptions o, const std::atomic<bool>* cancel) {
  o.read.stop = cancel;
  o.fusion.stop = cancel;
  o.calibration.ml.stop = cancel;
  return o;
}

}  // namespace

bool LiveJob::refitting() const { return snapshot_->refit.valid(); }

namespace {

/// One snapshot of the job's files: the spec the run reads (its paths the snapshot's), what it
/// was made from.
struct Taken {
  JobSpec run;
  RunInputs inputs;
};

/// The job's files copied into `d`, each recording to its last complete line, the coils the
/// bore has reached whose log is there (a coil's copy written again only when its log changed).
Taken take_snapshot(const JobSpec& spec, const std::filesystem::path& folder, const std::filesystem::path& d,
                    std::vector<std::string>& coil_copies) {
  Taken t;
  t.run = spec;
  t.inputs.stations = complete_lines(spec.stations);
  write_file_atomic(d / "stations.csv", t.inputs.stations);
  t.run.stations = d / "stations.csv";
  t.run.coils.clear();
  t.inputs.rest = rest_of(spec, folder);
  const std::optional<double> reached = last_md(t.inputs.stations);
  coil_copies.resize(spec.coils.size());
  for (std::size_t i = 0; i < spec.coils.size(); ++i) {
    std::error_code ec;
    if (!std::filesystem::exists(spec.coils[i].log, ec) || std::filesystem::file_size(spec.coils[i].log, ec) == 0) continue;
    if (reached && spec.coils[i].md_m > *reached + kMdRoundingM) continue;  // not reached yet
    JobCoil c = spec.coils[i];
    c.log = d / fmt::format("coil-{}.csv", i);
    const std::string st = stamp(spec.coils[i].log);
    if (coil_copies[i] != st) write_file_atomic(c.log, complete_lines(spec.coils[i].log)), coil_copies[i] = st;
    t.inputs.coils.push_back(coil_key(c, st));
    t.run.coils.push_back(std::move(c));
  }
  return t;
}

}  // namespace

bool LiveJob::refresh() {
  const auto started = std::chrono::steady_clock::now();
  Snapshot& snap = *snapshot_;
  if (options_.job.read.stop && options_.job.read.stop->load()) snap.cancel = true;
  JobSpec spec;
  std::string fp;
  const auto fail = [&](const std::string& what) {
    const bool changed = what != error_;
    error_ = what, error_utc_s_ = now_utc_s();
    snap.fingerprint = fp;
    if (changed) ++version_;
    return changed;
  };
  try {
    const bool refit = take_refit();
    spec = read_job_spec(job_file_);
    fp = fingerprint_of(job_file_, spec);
    if (fp == snap.fingerprint && !refit) return false;
    Taken t = take_snapshot(spec, job_file_.parent_path(), snap.dir, snap.coil_copies);
    std::optional<JobResult> r;
    const bool same = result_ && snap.state.same_as(t.inputs);
    if (refit && same) r = *result_;  // the refit, on what the job is now
    else if (result_ && snap.state.grown_into(t.inputs)) r = extend_job(*result_, t.run, options_.job);
    extended_ = r.has_value() && !(refit && same);
    if (!r) r = run_fully(spec, t.run);
    finish(std::move(*r), spec, std::move(t.inputs), fp, started);
    start_refit(t.run);
    return true;
  } catch (const Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    return fail(as_the_jobs(e.what(), snap.dir, spec));
  }
}

JobResult LiveJob::run_fully(const JobSpec& spec, JobSpec run) {
  Snapshot& snap = *snapshot_;
  const std::string procedure = stamp(spec.procedure);
  const bool kept = !snap.calibration.empty() && snap.procedure_stamp == procedure && spec.thermal.empty();
  if (kept && !spec.procedure.empty()) run.procedure.clear(), run.calibration = snap.calibration;
  JobResult r = run_job(run, options_.job);
  if (!kept && !spec.procedure.empty() && spec.thermal.empty()) {
    snap.calibration = snap.dir / "calibration.json";
    write_file_atomic(snap.calibration, calibration_to_json(r.calibration, r.procedure ? &*r.procedure : nullptr));
    snap.procedure_stamp = procedure;
  }
  snap.run_rows = r.stations_log.rows.size(), snap.run_fixes = r.fixes.size();
  return r;
}

void LiveJob::finish(JobResult r, const JobSpec& spec, RunInputs inputs, const std::string& fp,
                     std::chrono::steady_clock::time_point started) {
  // What only the screen reads, as JOB.json has it now.
  r.job.utilities = spec.utilities, r.job.as_built = spec.as_built;
  SteerPicture picture = steer_picture(r, options_);
  r.job.stations = spec.stations;
  result_ = std::move(r);
  picture_ = std::move(picture);
  error_.clear();
  snapshot_->state = std::move(inputs);
  snapshot_->fingerprint = fp;
  updated_utc_s_ = now_utc_s();
  compute_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ++version_;
}

void LiveJob::start_refit(const JobSpec& run) {
  Snapshot& snap = *snapshot_;
  if (snap.refit.valid() || !extended_) return;
  const std::size_t rows = result_->stations_log.rows.size(), fixes = result_->fixes.size();
  const double g = 1.0 + options_.refit_growth;
  const bool more_rows = rows >= static_cast<std::size_t>(g * static_cast<double>(snap.run_rows)) &&
                         rows >= snap.run_rows + static_cast<std::size_t>(options_.refit_min_rows);
  const bool more_fixes = fixes > snap.run_fixes && fixes >= static_cast<std::size_t>(g * static_cast<double>(snap.run_fixes));
  if (!(more_rows || more_fixes) || rows < snap.refit_failed_rows) return;
  // Its own copy of the stations (the snapshot's is rewritten by every refresh); the coils'
  // copies change only with their logs, when the state is not taken on but run again.
  JobSpec refit = run;
  refit.stations = snap.dir / "refit-stations.csv";
  write_file_atomic(refit.stations, snap.state.stations);
  if (!snap.calibration.empty() && !refit.procedure.empty() && refit.thermal.empty())
    refit.procedure.clear(), refit.calibration = snap.calibration;
  snap.refit_inputs = snap.state;
  const JobOptions o = refit_options(options_.job, &snap.cancel);
  snap.refit = std::async(options_.refit_in_background ? std::launch::async : std::launch::deferred,
                          [refit, o] { return run_job(refit, o); });
}

bool LiveJob::take_refit() {
  Snapshot& snap = *snapshot_;
  if (!snap.refit.valid()) return false;
  if (options_.refit_in_background && snap.refit.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  try {
    JobResult r = snap.refit.get();
    if (!snap.refit_inputs.grown_into(snap.state)) return false;  // the job changed meanwhile: run again already
    snap.run_rows = r.stations_log.rows.size(), snap.run_fixes = r.fixes.size();
    result_ = std::move(r);
    snap.state = std::move(snap.refit_inputs);
    snap.fingerprint.clear();  // taken on to what arrived meanwhile by this refresh
    return true;
  } catch (const Interrupted&) {
    if (options_.job.read.stop && options_.job.read.stop->load()) throw;
    return false;
  } catch (const std::exception&) {
    // What the held estimates took the rows with stays: the next refit waits for more rows.
    snap.refit_failed_rows = static_cast<std::size_t>((1.0 + options_.refit_growth) *
                                                      static_cast<double>(result_ ? result_->stations_log.rows.size() : 0));
    throw;
  }
}

bool LiveJob::settle() {
  if (!snapshot_->refit.valid()) return false;
  snapshot_->refit.wait();
  snapshot_->fingerprint.clear();
  return refresh();
}

}  // namespace hddcal
