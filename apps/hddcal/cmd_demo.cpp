// hddcal demo: the paper's experiment end to end. Simulate the paper's unit, run the
// calibration procedure, calibrate, then locate a coil at 5–40 m over random poses with and
// without the correction (the paper's Fig. 3 against Fig. 8); then a whole simulated crossing
// run as one job, from the raw recordings to the fused path, against its truth; last, the field
// while drilling: a synthetic storm as the base station's record, the calibration and the job
// under it with and without the base station and the site's reference shots.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <tuple>
#include <unistd.h>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/statistics.hpp"
#include "hddcal/io/job_spec.hpp"
#include "hddcal/job/job.hpp"
#include "hddcal/simulation/job_simulation.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/iaga2002.hpp"
#include "hddcal/simulation/storm_simulation.hpp"
#include "hddcal/output/report.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "hddcal/navigation/tracking/tracking_pipeline.hpp"

namespace hddcal::cli {

namespace {

/// The angles of Table 1 against the ml calibration (±1σ) and the paper's.
void print_calibrations(const SimulationSpec& spec, const Calibration& ml, const Calibration& paper) {
  static const char* ang[] = {"azimuth", "pitch", "roll"};
  fmt::print("Calibration (deg)\n{:<6} {:<8} {:>9} {:>19} {:>10}\n", "triad", "angle", "Table 1", "ml (±1σ)", "paper");
  for (std::size_t k = 0; k < ml.triads.size(); ++k)
    for (int i = 0; i < 3; ++i)
      fmt::print("{:<6} {:<8} {:>9.2f} {:>10.4f} ±{:<7.4f} {:>10.4f}\n", ml.triads[k].triad.name, ang[i],
                 spec.triads[k].misalignment_deg[i], rad2deg(ml.triads[k].angles_rad[i]),
                 rad2deg(ml.triads[k].sigma_rad().value()[i]), rad2deg(paper.triads[k].angles_rad[i]));
}

/// The simulated epochs as a tracking recording (what the unit would have written).
SensorLog tracking_recording(const std::vector<Triad>& triads, const std::vector<TrackingEpoch>& epochs) {
  SensorLog log;
  log.source = "simulated tracking";
  log.triads = triads;
  for (std::size_t j = 1; j < triads.size(); ++j) log.coils.push_back("coil" + std::to_string(j));
  for (std::size_t i = 0; i < epochs.size(); ++i) {
    SensorLog::Row r;
    r.line = i + 1, r.readings = epochs[i].earth, r.coil = epochs[i].coil, r.coil_moment_N = epochs[i].moment_N;
    log.rows.push_back(std::move(r));
  }
  return log;
}

constexpr std::array<double, 8> kEdges{5, 10, 15, 20, 25, 30, 35, 40.0001};  ///< range bins (m)

/// The epochs located by the tracking pipeline raw, with the paper's calibration and with
/// ml's (`methods`); the errors against the truth per range bin, and the report's data.
ReportTracking track_methods(const std::vector<Triad>& triads, const std::vector<TrackingEpoch>& epochs,
                             const std::array<const Calibration*, 3>& methods,
                             std::vector<std::vector<std::vector<double>>>& err) {
  const SensorLog log = tracking_recording(triads, epochs);
  static const char* names[] = {"raw (no correction)", "paper", "ml"};
  ReportTracking rt;
  rt.title = fmt::format("{} simulated epochs of the paper's unit", epochs.size());
  for (const auto& e : epochs) rt.truth_N.push_back(e.position_N);
  err.assign(3, std::vector<std::vector<double>>(kEdges.size() - 1));
  for (std::size_t m = 0; m < 3; ++m) {
    const TrackRun run = track_recording(log, methods[m], TrackRunOptions{});
    const std::vector<double> e = fix_errors(run, rt.truth_N);
    ReportTracking::Series series{names[m], {}, {}};
    for (std::size_t i = 0; i < e.size(); ++i) {
      const double range = rt.truth_N[i].norm();
      const long bin = std::upper_bound(kEdges.begin(), kEdges.end(), range) - kEdges.begin() - 1;
      err[m][static_cast<std::size_t>(std::clamp<long>(bin, 0, 6))].push_back(e[i]);
      series.range_m.push_back(range), series.value_m.push_back(e[i]);
      if (m == 2) rt.positions_N.push_back(run.epochs[i].fix.position_N);
    }
    rt.error_vs_range.push_back(std::move(series));
  }
  return rt;
}

void print_errors(const std::vector<std::vector<std::vector<double>>>& err, std::size_t epochs) {
  fmt::print("\nCoil position error against range, {} epochs (median / max, m): the paper's Fig. 3 "
             "(raw) against Fig. 8 (calibrated)\n{:<10} {:>6} {:>17} {:>17} {:>17}\n",
             epochs, "range (m)", "epochs", "raw", "paper", "ml");
  for (std::size_t b = 0; b + 1 < kEdges.size(); ++b) {
    fmt::print("{:>4.0f}–{:<4.0f} {:>6}", kEdges[b], std::floor(kEdges[b + 1]), err[0][b].size());
    for (std::size_t m = 0; m < 3; ++m) {
      const auto& v = err[m][b];
      fmt::print(" {:>8.3f} / {:<6.3f}", median(v), v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()));
    }
    fmt::print("\n");
  }
}

/// A simulated crossing run as one job (simulate_job into `dir`, then run_job): the horizontal
/// error of the survey alone and of the fused path against the truth along the bore.
void print_job(std::uint64_t seed, const std::filesystem::path& dir) {
  JobSimSpec spec;
  spec.seed = seed;
  const SimulatedJob sim = simulate_job(spec);
  write_simulated_job(sim, dir);
  JobOptions o;
  o.read = cli_read_options();
  const JobResult r = run_job(read_job_spec(dir / "job.json"), o);
  fmt::print("\nA crossing as one job ({} in {}): a unit misaligned up to 3°, {} stations, {} coils, {} BHA "
             "poles\n",
             sim.job.name, dir.string(), r.stations.size(), r.coils.size(), sim.truth.poles_nT_m2.size());
  for (const auto& line : r.log) fmt::print("  {}\n", line);
  std::vector<double> survey, fused;
  for (std::size_t i = 0; i < r.stations.size(); ++i) {
    survey.push_back((r.path.survey.position_N[i] - sim.truth.stations[i].position_N).head<2>().norm());
    fused.push_back((r.path.position_N()[i] - sim.truth.stations[i].position_N).head<2>().norm());
  }
  fmt::print("Horizontal error against the truth (m): survey alone median {:.2f}, max {:.2f}; fused with the coils "
             "median {:.3f}, max {:.3f}\n",
             median(survey), *std::max_element(survey.begin(), survey.end()), median(fused),
             *std::max_element(fused.begin(), fused.end()));
}

/// The worst misalignment error (deg) of `cal` against the unit's truth.
double worst_error_deg(const SimulationSpec& unit, const Calibration& cal) {
  double worst = 0.0;
  for (std::size_t k = 0; k < cal.triads.size(); ++k)
    for (int i = 0; i < 3; ++i)
      worst = std::max(worst, std::abs(rad2deg(cal.triads[k].angles_rad[i]) - unit.triads[k].misalignment_deg[i]));
  return worst;
}

/// The calibration under the storm (a procedure a step a minute in its main phase): the worst
/// misalignment error with the base station, without it, and under a constant field.
void print_storm_calibration(std::uint64_t seed, const BaseStationRecord& storm, double start_utc_s) {
  SimulationSpec spec = simulation_preset(Preset::Random, seed);
  spec.seed = seed;
  spec.start_utc_s = start_utc_s, spec.step_interval_s = 60.0;
  spec.mag_noise_nT = 3.0;  // a unit that averages its readings at each step
  // The table's field turned as the record's own horizontal field points (the correction's).
  spec.declination_deg = rad2deg(std::atan2(storm.field_NED_nT.front().y(), storm.field_NED_nT.front().x()));
  SimulationSpec calm = spec;
  spec.field_variation = &storm;
  const Simulation varied = simulate_procedure(spec), constant = simulate_procedure(calm);
  CalibrationOptions with;
  with.field.base_station = &storm;
  const Calibration a = calibrate(varied.recording, with), b = calibrate(varied.recording), c = calibrate(constant.recording);
  const bool flagged = std::any_of(b.flags.begin(), b.flags.end(), [](const QualityFlag& f) { return f.code == FlagCode::FieldVaried; });
  fmt::print("Calibration under it (a random unit, a step a minute from {}): worst misalignment error {:.4f}° with the "
             "base station, {:.4f}° without ({}), {:.4f}° under a constant field\n",
             format_iso_utc(start_utc_s).substr(0, 16), worst_error_deg(spec, a), worst_error_deg(spec, b),
             flagged ? "flagged field_varied" : "not flagged", worst_error_deg(spec, c));
}

/// The field while drilling: a synthetic storm written as a base station's record in `dir`, a
/// procedure and a job simulated under it; the job run with the WMM alone, with the base
/// station, with the site's reference shots, and with both: the survey alone's error at the exit.
void print_storm(std::uint64_t seed, const std::filesystem::path& dir) {
  StormSpec st;
  st.seed = seed;
  const BaseStationRecord storm = synthetic_storm(st);
  std::filesystem::create_directories(dir);
  write_outputs({{(dir / "storm.min").string(), iaga2002_text(storm)}});
  const double main_phase = st.start_utc_s + (st.onset_h + 1.0) * 3600.0;
  fmt::print("\nThe field while drilling: a synthetic storm (Dst {:.0f} nT, its onset at {}; {}) as the base station's "
             "record\n",
             st.dst_nT, format_iso_utc(st.start_utc_s + st.onset_h * 3600.0).substr(0, 16), (dir / "storm.min").string());
  print_storm_calibration(seed, storm, main_phase);
  // Five crossings (seeds seed … seed + 4) drilled through it, each run four ways.
  const std::vector<std::tuple<const char*, bool, bool>> ways{{"WMM", false, false},
                                                             {"WMM and base station", false, true},
                                                             {"reference shots", true, false},
                                                             {"reference shots and base station", true, true}};
  std::vector<std::vector<double>> exits(ways.size());
  JobOptions o;
  o.read = cli_read_options();
  for (std::uint64_t s = seed; s < seed + 5; ++s) {
    JobSimSpec js;
    js.seed = s;
    js.base_station_files = {dir / "storm.min"};
    js.start_utc_s = main_phase;
    js.reference_shots = true;
    const SimulatedJob sim = simulate_job(js);
    const std::filesystem::path folder = dir / fmt::format("job-{}", s);
    write_simulated_job(sim, folder);
    const JobSpec whole = read_job_spec(folder / "job.json");
    for (std::size_t w = 0; w < ways.size(); ++w) {
      JobSpec job = whole;
      if (!std::get<1>(ways[w])) job.reference_shots.reset();
      if (!std::get<2>(ways[w])) job.base_station.clear();
      const JobResult r = run_job(job, o);
      exits[w].push_back(
          (r.path.survey.position_N.back() - sim.truth.stations[r.station_rows.back()].position_N).head<2>().norm());
    }
  }
  fmt::print("Five crossings drilled through it (seeds {}–{}), the survey alone's horizontal error at the exit, median "
             "(largest):",
             seed, seed + 4);
  for (std::size_t w = 0; w < ways.size(); ++w)
    fmt::print("{} {} {:.2f} m ({:.2f})", w == 0 ? "" : ";", std::get<0>(ways[w]), median(exits[w]),
               *std::max_element(exits[w].begin(), exits[w].end()));
  fmt::print("\n");
}

}  // namespace

Action add_demo(CLI::App& app) {
  struct Args {
    std::uint64_t seed = 1;
    int epochs = 300;
    std::string report, job_dir;
  };
  auto a = std::make_shared<Args>();
  app.add_option("--seed", a->seed, "random seed of the simulated procedure")->capture_default_str();
  app.add_option("--epochs", a->epochs, "tracking epochs")->capture_default_str()->check(at_least(1));
  app.add_option("--report", a->report, "also write the report (HTML): the ml calibration and the tracking errors");
  app.add_option("--job-dir", a->job_dir, "keep the simulated job's recordings in this folder (default: a temporary one, removed)");
  return [a]() {
    SimulationSpec spec = simulation_preset(Preset::Paper, a->seed);
    spec.seed = a->seed;
    const Simulation sim = simulate_procedure(spec);
    fmt::print("Simulated the paper's unit (Zikmund & Včelák, Table 1): 1 accelerometer, 2 "
               "magnetometers;\n{} + {} steps, noise {} mg / {} nT, step errors σ {}°, tilt σ {}°, "
               "pointing σ {} nT, gradient σ {} nT.\n\n",
               spec.roll_steps, spec.azimuth_steps, spec.acc_noise_mg, spec.mag_noise_nT,
               spec.step_error_deg, spec.tilt_deg, spec.pointing_nT, spec.gradient_nT);
    const Calibration ml = calibrate(sim.recording);
    CalibrationOptions paper_method;
    paper_method.method = Method::Paper;
    const Calibration paper = calibrate(sim.recording, paper_method);
    print_calibrations(spec, ml, paper);
    TrackingSimSpec ts;
    ts.epochs = a->epochs;
    ts.seed = a->seed + 1000;
    const auto epochs = simulate_tracking(spec, ts);
    std::vector<std::vector<std::vector<double>>> err;
    const ReportTracking rt = track_methods(sim.recording.triads, epochs, {nullptr, &paper, &ml}, err);
    print_errors(err, epochs.size());
    if (!a->report.empty()) {
      ReportInput in;
      in.title = "hddcal demo: the paper's experiment on a simulated unit";
      in.generated = generated_line(fmt::format("demo --seed {}", a->seed));
      in.calibration = &ml;
      in.recording = &sim.recording;
      in.tracking = rt;
      write_outputs({{a->report, report_html(in)}});
      fmt::print("\nReport: {}\n", a->report);
    }
    const std::filesystem::path dir = a->job_dir.empty() ? std::filesystem::temp_directory_path() /
                                                               fmt::format("hddcal-demo-job-{}", ::getpid())
                                                         : std::filesystem::path(a->job_dir);
    try {
      print_job(a->seed, dir);
      print_storm(a->seed, dir / "storm");
    } catch (...) {
      if (a->job_dir.empty()) std::filesystem::remove_all(dir);
      throw;
    }
    if (a->job_dir.empty()) std::filesystem::remove_all(dir);
    return 0;
  };
}

}  // namespace hddcal::cli
