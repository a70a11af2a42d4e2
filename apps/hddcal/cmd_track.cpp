// hddcal track TRACKING.csv [--calibration CALIBRATION.json] --coil-moment N,E,D -o POSITIONS.csv
//              [--report REPORT.html [--truth TRUTH.json]]
#include <fmt/format.h>

#include <algorithm>

#include "commands.hpp"
#include "hddcal/core/errors.hpp"
#include "format.hpp"
#include "hddcal/io/interference_json.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/io/plausibility.hpp"
#include "site_option.hpp"
#include "hddcal/output/report.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/tracking/tracking_pipeline.hpp"
#include "hddcal/output/tracking_report.hpp"

namespace hddcal::cli {
namespace {

struct TrackArgs {
  std::string input, calibration, output, report, truth, fixes_out, ranging_out, interference;
  std::vector<double> moment, positions, initial, coil_position;
  std::optional<double> md, md_b, coil_sigma, declination;
  std::string reference;
  SiteArgs site;
  TrackRunOptions o;
};

/// The pipeline's options from the arguments: the moment, the magnetometer positions (three
/// numbers each), the first guess, the Earth-field reference.
/// The fix for a bore path of --fixes-out (or a ranging fix of --ranging-out): --md,
/// --coil-position (--fixes-out), --coil-sigma and the declination (--declination, or the
/// REFERENCE.json's or the site's).
std::optional<StationFixOptions> station_fix_options(const TrackArgs& a) {
  const bool fixes = !a.fixes_out.empty(), ranging = !a.ranging_out.empty();
  refuse_unused({{"--coil-position", !a.coil_position.empty() && !fixes}, {"--coil-sigma", a.coil_sigma && !fixes}},
                "without --fixes-out");
  refuse_unused({{"--md-b", a.md_b.has_value() && !ranging}}, "without --ranging-out");
  if (!fixes && !ranging) {
    refuse_unused({{"--md", a.md.has_value()}, {"--declination", a.declination.has_value()}},
                  "without --fixes-out or --ranging-out");
    return std::nullopt;
  }
  if (fixes && a.coil_position.size() != 3)
    throw ArgumentError("--fixes-out: give the coil's surveyed --coil-position N,E,TVD (m), and --md where the log has "
                        "no md_m column");
  if (ranging && !a.md_b) throw ArgumentError("--ranging-out: give --md-b, the coil's md in the other bore (m)");
  const char* what = fixes ? "--fixes-out" : "--ranging-out";
  const TakenReference r = take_reference(a.reference, a.site);
  if (a.declination && r.declination_deg)
    throw ArgumentError("--declination: the reference gives the declination already");
  if (!a.declination && !r.declination_deg)
    throw ArgumentError(fmt::format("{}: the fix is in true north: give --declination DEG, or --reference REFERENCE.json "
                                    "or --site/--date", what));
  StationFixOptions f;
  f.md_m = a.md;
  if (fixes) f.coil_N = Eigen::Vector3d(a.coil_position[0], a.coil_position[1], a.coil_position[2]);
  f.coil_sigma_m = a.coil_sigma.value_or(0.0);
  f.declination_rad = deg2rad(a.declination ? *a.declination : *r.declination_deg);
  try {
    f.validate();
  } catch (const ArgumentError& e) {
    throw ArgumentError(fmt::format("{}: {}", what, e.what()));
  }
  return f;
}

/// The station fixes of --fixes-out / --ranging-out, stations without an ok epoch warned of.
StationFixes fixes_of(const TrackRun& run, const StationFixOptions& fix, const char* what) {
  StationFixes fixes;
  try {
    fixes = station_fixes(run, fix);
  } catch (const ArgumentError& e) {
    const bool no_md = std::string_view(e.what()).find("no md") != std::string_view::npos;
    throw ArgumentError(fmt::format("{}: {}{}", what, e.what(), no_md ? ": give --md" : ""));
  }
  for (const auto& why : fixes.left_out) fmt::print(stderr, "hddcal: warning: {}: left out {}\n", what, why);
  return fixes;
}

TrackRunOptions run_options(const TrackArgs& a) {
  TrackRunOptions o = a.o;
  if (a.moment.size() == 3) {
    o.coil_moment_N = Eigen::Vector3d(a.moment[0], a.moment[1], a.moment[2]);
    check_coil_moment(*o.coil_moment_N, "--coil-moment:");
  }
  for (double p : a.positions)
    if (!std::isfinite(p) || std::abs(p) > 100) throw ArgumentError("--mag-positions: every coordinate finite and within 100 m");
  if (!a.positions.empty()) {
    if (a.positions.size() % 3 != 0)
      throw ArgumentError(fmt::format("--mag-positions: {} numbers (x,y,z per magnetometer, m)", a.positions.size()));
    o.tracking.mag_positions_H.clear();
    for (std::size_t k = 0; k + 2 < a.positions.size(); k += 3)
      o.tracking.mag_positions_H.emplace_back(a.positions[k], a.positions[k + 1], a.positions[k + 2]);
  }
  if (a.initial.size() == 3) o.tracking.initial_N = Eigen::Vector3d(a.initial[0], a.initial[1], a.initial[2]);
  const TakenReference r = take_reference(a.reference, a.site);
  o.earth_reference.reference_field_nT = r.field_nT;
  o.earth_reference.reference_dip_deg = r.dip_deg;
  o.raw_fixes = !a.report.empty();
  o.validate();
  return o;
}

/// The magnetometers' count against the positions given, in the CLI's words.
void check_positions(const TrackArgs& a, std::size_t mags) {
  if (!a.positions.empty() && a.positions.size() != 3 * mags)
    throw ArgumentError(fmt::format("--mag-positions: {} numbers for {} magnetometers (x,y,z each, m)",
                                    a.positions.size(), mags));
}

int run_track(const TrackArgs& a) {
  check_outputs({a.input, a.calibration, a.truth, a.interference}, {a.output, a.report, a.fixes_out, a.ranging_out});
  TrackRunOptions o = run_options(a);  // options refused before any reading
  const std::optional<StationFixOptions> fix = station_fix_options(a);
  set_current_input(a.input);
  std::optional<Calibration> cal;
  if (!a.calibration.empty()) cal = read_calibration(a.calibration);
  const Calibration* c = cal ? &*cal : nullptr;
  TrackRun run;
  if (!a.interference.empty()) {
    set_current_input(a.interference);
    o.interference_H = read_interference_summary(a.interference).field_H_nT;
    set_current_input(a.input);
  }
  if (is_tracking_log(a.input)) {
    run = track_log(a.input, c, o, cli_read_options());
    check_positions(a, run.triads.empty() ? 0 : run.triads.size() - 1);
  } else {
    const SensorLog log = read_sensor_log(a.input, cli_read_options());
    if (cal) require_triads(*cal, a.calibration, log.triads, a.input);
    check_positions(a, log.triads.empty() ? 0 : log.triads.size() - 1);
    run = track_recording(log, c, o);
  }
  std::vector<Eigen::Vector3d> truth;
  if (!a.truth.empty()) {
    truth = read_tracking_truth(a.truth);
    if (truth.size() != run.epochs.size())
      throw InputError(a.truth, 0, 0, fmt::format("{} epochs, the tracking {} has {}", truth.size(),
                                                  run.from_log ? "log" : "recording", run.epochs.size()));
  }
  std::vector<std::pair<std::filesystem::path, std::string>> files{{a.output, tracking_to_csv(run)}};
  if (fix && !a.fixes_out.empty()) files.emplace_back(a.fixes_out, path_fixes_to_csv(fixes_of(run, *fix, "--fixes-out").fixes));
  if (fix && !a.ranging_out.empty()) {
    // The coil in the other bore, relative to this unit turned to true north with its own
    // attitude at the epoch: a ranging fix.
    std::vector<RangingFix> ranging;
    for (const PathFix& f : fixes_of(run, *fix, "--ranging-out").fixes)
      ranging.push_back({f.md_m, *a.md_b, f.md_text, "", 0, f.rel_N, f.rel_covariance_N, RangingFix::Attitude::Epoch});
    files.emplace_back(a.ranging_out, ranging_fixes_to_csv(ranging));
  }
  if (!a.report.empty()) {
    ReportInput in;
    in.title = "hddcal tracking report: " + run.source;
    in.generated = generated_line("track");
    in.calibration = c;
    in.tracking = tracking_report_data(run, truth, c ? std::string("calibrated (") + to_string(c->method) + ")"
                                                     : std::string("calibrated"));
    files.emplace_back(a.report, report_html(in));
  }
  write_outputs(files);
  return 0;
}

}  // namespace

Action add_track(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  app.add_option("tracking", a->input, "tracking recording (CSV, formats.md)")->required();
  app.add_option("--calibration", a->calibration, "calibration (JSON); without it the raw readings are used");
  app.add_option("--coil-moment", a->moment, "coil moment in N: N,E,D (A·m²); else per-row coil_m_n/e/d")
      ->delimiter(',')->expected(3);
  app.add_option("--mag-positions", a->positions,
                 "magnetometer positions in H: x1,y1,z1,x2,y2,z2,... (m), one triple per magnetometer")
      ->delimiter(',')->expected(3, 3 * 64);
  app.add_option("--initial", a->initial, "first guess of the coil position in N: N,E,D (m)")->delimiter(',')->expected(3);
  app.add_option("--coil-noise", a->o.tracking.coil_noise_nT, "coil-field noise per component, nT")->capture_default_str()->check(positive());
  app.add_option("--acc-sigma", a->o.acc_sigma_mg, "accelerometer noise σ per reading, mg (default: the calibration's)")
      ->check(positive());
  app.add_option("--mag-sigma", a->o.mag_sigma_nT, "magnetometer noise σ per reading, nT (default: the calibration's)")
      ->check(positive());
  app.add_option("--coil-moment-sigma", a->o.moment_rel_sigma, "relative σ of the coil moment (0.01 = 1 %)")->check(non_negative());
  app.add_option("--mag-position-sigma", a->o.mag_position_sigma_m, "σ per component of the magnetometer positions, m")
      ->check(non_negative());
  app.add_option("--reference", a->reference,
                 "Earth-field QC of each epoch: TOTAL_nT,DIP_deg, or the site's REFERENCE.json");
  app.add_option("--interference", a->interference,
                 "the run's interference estimate (survey --interference-out EST.json): its correction of each "
                 "magnetometer subtracted before the orientation, as the survey did");
  add_site_options(app, a->site, false);
  const char* g = "Tracking logs (time_s column)";
  app.add_option("--coil-frequency", a->o.demodulation.coil_frequency_hz, "the coil's square-wave frequency, Hz")
      ->group(g)->capture_default_str()->check(positive());
  app.add_option("--mains", a->o.demodulation.mains_hz, "mains frequency, Hz")->group(g)->capture_default_str()->check(positive());
  app.add_option("--window", a->o.window_s, "cut a log without an epoch column into windows of this length, s")
      ->group(g)->check(positive());
  app.add_option("--settle", a->o.demodulation.settle_s, "leave out samples this long after a switch, s")
      ->group(g)->capture_default_str()->check(non_negative());
  app.add_option("-o,--output", a->output, "positions (CSV)")->required();
  app.add_option("--report", a->report, "also write a report (HTML): positions, and error or correction against range");
  app.add_option("--truth", a->truth, "true coil positions (JSON array of north_m, east_m, down_m) for the report's errors");
  const char* f = "A fix for path --fixes (the unit at one station, a surveyed coil)";
  app.add_option("--fixes-out", a->fixes_out,
                 "also write the run as coil fixes (FIXES.csv, docs/formats.md): per station (md) the ok epochs' mean, "
                 "in true north")
      ->group(f);
  app.add_option("--md", a->md,
                 "the unit's md while the coil was located (m, 0–100 km); without it, each epoch's md_m column of the log")
      ->group(f)
      ->check(CLI::Range(0.0, 100e3));
  app.add_option("--ranging-out", a->ranging_out,
                 "also write the run as ranging fixes (RANGING.csv, docs/intersect.md): the coil in another bore's BHA, "
                 "per station (md) the ok epochs' mean relative to this unit, in true north")
      ->group(f);
  app.add_option("--md-b", a->md_b, "with --ranging-out: the coil's md in the other bore (m, 0–100 km)")
      ->group(f)
      ->check(CLI::Range(0.0, 100e3));
  app.add_option("--coil-position", a->coil_position, "the coil's surveyed position N,E,TVD in the path's frame (m)")
      ->group(f)->delimiter(',')->expected(3);
  app.add_option("--coil-sigma", a->coil_sigma, "the coil position's 1σ per axis (m; default 0)")->group(f)->check(non_negative());
  app.add_option("--declination", a->declination, "the site's declination (deg, east +), where no REFERENCE.json or site gives it")
      ->group(f);
  return [a]() { return run_track(*a); };
}

}  // namespace hddcal::cli
