// hddcal track TRACKING.csv [--calibration CALIBRATION.json] --coil-moment N,E,D -o POSITIONS.csv
//              [--report REPORT.html [--truth TRUTH.json]]
#include <fmt/format.h>

#include <algorithm>

#include "commands.hpp"
#include "hddcal/core/errors.hpp"
#include "format.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/output/report.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/tracking.hpp"

namespace hddcal::cli {
namespace {

struct TrackArgs {
  std::string input, calibration, output, report, truth;
  std::vector<double> moment, positions, initial;
  TrackingOptions o;
};

/// The tracking options from the arguments: magnetometer positions (three numbers each, one
/// triple per magnetometer of the recording), the first guess.
TrackingOptions tracking_options(const TrackArgs& a, const SensorLog& log) {
  TrackingOptions o = a.o;
  const std::size_t mags = log.triads.size() - 1;
  if (!a.positions.empty()) {
    if (a.positions.size() != 3 * mags)
      throw ArgumentError(fmt::format("--mag-positions: {} numbers for {} magnetometers (x,y,z each, m)",
                                      a.positions.size(), mags));
    o.mag_positions_H.clear();
    for (std::size_t k = 0; k < mags; ++k)
      o.mag_positions_H.emplace_back(a.positions[3 * k], a.positions[3 * k + 1], a.positions[3 * k + 2]);
  } else if (o.mag_positions_H.size() < mags) {
    throw ArgumentError(fmt::format("{} magnetometers: give their positions with --mag-positions", mags));
  }
  if (a.initial.size() == 3) o.initial_N = Eigen::Vector3d(a.initial[0], a.initial[1], a.initial[2]);
  return o;
}

/// The report's tracking data from the fixes (and the raw fixes, with a calibration).
struct TrackReport {
  ReportTracking rt;
  ReportTracking::Series raw{"raw (no correction)", {}, {}}, calibrated{"calibrated", {}, {}};

  void add(const CoilFix& fix, const CoilFix* raw_fix, const Eigen::Vector3d* truth) {
    rt.positions_N.push_back(fix.position_N);
    const double range = truth ? truth->norm() : fix.range_m;
    if (truth) calibrated.range_m.push_back(range), calibrated.value_m.push_back((fix.position_N - *truth).norm());
    if (raw_fix) {
      raw.range_m.push_back(range);
      raw.value_m.push_back(truth ? (raw_fix->position_N - *truth).norm() : (fix.position_N - raw_fix->position_N).norm());
    }
  }
  std::string html(const SensorLog& log, const Calibration* cal, bool have_truth) {
    if (!have_truth) {
      rt.value_label = "shift by the correction (m)";
      if (cal) rt.error_vs_range.push_back({"|corrected − raw|", raw.range_m, raw.value_m});
    } else {
      if (cal) rt.error_vs_range.push_back(raw);
      if (cal) calibrated.name = std::string("calibrated (") + to_string(cal->method) + ")";
      rt.error_vs_range.push_back(calibrated);
    }
    ReportInput in;
    in.title = "hddcal tracking report: " + log.source;
    in.generated = generated_line("track");
    in.calibration = cal;
    in.tracking = rt;
    return report_html(in);
  }
};

int run_track(const TrackArgs& a) {
  check_outputs({a.input, a.calibration, a.truth}, {a.output, a.report});
  set_current_input(a.input);
  const SensorLog log = read_sensor_log(a.input);
  if (log.coils.empty() || log.coils.size() != log.triads.size() - 1)
    throw InputError(a.input, 1, 1, "tracking needs acc, mag1…magN and as many coil1…coilN columns");
  std::optional<Calibration> cal;
  if (!a.calibration.empty()) cal = read_calibration(a.calibration);
  if (cal) require_triads(*cal, a.calibration, log.triads, a.input);
  const TrackingOptions o = tracking_options(a, log);
  std::vector<Eigen::Vector3d> truth;
  if (!a.truth.empty()) {
    truth = read_tracking_truth(a.truth);
    if (truth.size() != log.rows.size())
      throw InputError(a.truth, 0, 0, fmt::format("{} epochs, the tracking recording has {}", truth.size(), log.rows.size()));
  }
  TrackReport report;
  report.rt.title = log.source;
  report.rt.truth_N = truth;
  std::string out = "epoch,north_m,east_m,down_m,range_m,azimuth_deg,pitch_deg,roll_deg,residual_nT,quality\n";
  const auto epoch_col = std::find(log.id_names.begin(), log.id_names.end(), "epoch") - log.id_names.begin();
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const auto& row = log.rows[i];
    Eigen::Vector3d m;
    if (a.moment.size() == 3) m = Eigen::Vector3d(a.moment[0], a.moment[1], a.moment[2]);
    else if (row.coil_moment_N) m = *row.coil_moment_N;
    else throw InputError(a.input, row.line, 1, "no coil moment: give --coil-moment or coil_m_n/e/d columns");
    const CoilFix f = locate_coil(log.triads, row.readings, row.coil, m, cal ? &*cal : nullptr, o);
    if (!a.report.empty()) {
      std::optional<CoilFix> raw;
      if (cal) raw = locate_coil(log.triads, row.readings, row.coil, m, nullptr, o);
      report.add(f, raw ? &*raw : nullptr, truth.empty() ? nullptr : &truth[i]);
    }
    const auto e = static_cast<std::size_t>(epoch_col);
    out += fmt::format("{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{}\n",
                       e < row.ids.size() ? row.ids[e] : std::to_string(i), f.position_N[0], f.position_N[1],
                       f.position_N[2], f.range_m, rad2deg(f.unit.azimuth), rad2deg(f.unit.pitch),
                       rad2deg(f.unit.roll), f.residual_nT, to_string(f.quality));
  }
  std::vector<std::pair<std::filesystem::path, std::string>> files{{a.output, out}};
  if (!a.report.empty()) files.emplace_back(a.report, report.html(log, cal ? &*cal : nullptr, !truth.empty()));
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
  app.add_option("--coil-noise", a->o.coil_noise_nT, "coil-field noise per component, nT")->capture_default_str()->check(positive());
  app.add_option("-o,--output", a->output, "positions (CSV)")->required();
  app.add_option("--report", a->report, "also write a report (HTML): positions, and error or correction against range");
  app.add_option("--truth", a->truth, "true coil positions (JSON array of north_m, east_m, down_m) for the report's errors");
  return [a]() { return run_track(*a); };
}

}  // namespace hddcal::cli
