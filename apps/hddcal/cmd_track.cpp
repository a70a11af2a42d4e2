// hddcal track TRACKING.csv [--calibration CALIBRATION.json] --coil-moment N,E,D -o POSITIONS.csv
//              [--report REPORT.html [--truth TRUTH.json]]
#include <fmt/format.h>

#include "commands.hpp"
#include "hddcal/core/errors.hpp"
#include "format.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/output/report.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/tracking.hpp"

namespace hddcal::cli {

Action add_track(CLI::App& app) {
  struct Args {
    std::string input, calibration, output, report, truth;
    std::vector<double> moment, positions, initial;
    TrackingOptions o;
  };
  auto a = std::make_shared<Args>();
  app.add_option("tracking", a->input, "tracking recording (CSV, formats.md)")->required();
  app.add_option("--calibration", a->calibration, "calibration (JSON); without it the raw readings are used");
  app.add_option("--coil-moment", a->moment, "coil moment in N: N,E,D (A·m²); else per-row coil_m_n/e/d")
      ->delimiter(',')->expected(3);
  app.add_option("--mag-positions", a->positions, "magnetometer positions in H: x1,y1,z1,x2,y2,z2 (m)")
      ->delimiter(',')->expected(6);
  app.add_option("--initial", a->initial, "first guess of the coil position in N: N,E,D (m)")->delimiter(',')->expected(3);
  app.add_option("--coil-noise", a->o.coil_noise_nT, "coil-field noise per component, nT")->capture_default_str();
  app.add_option("-o,--output", a->output, "positions (CSV)")->required();
  app.add_option("--report", a->report, "also write a report (HTML): positions, and error or correction against range");
  app.add_option("--truth", a->truth, "true coil positions (JSON array of north_m, east_m, down_m) for the report's errors");
  return [a]() {
    set_current_input(a->input);
    const SensorLog log = read_sensor_log(a->input);
    if (log.coils.size() != 2 || log.triads.size() != 3)
      throw InputError(a->input, 1, 1, "tracking needs acc, mag1, mag2 and coil1, coil2 columns");
    std::optional<Calibration> cal;
    if (!a->calibration.empty()) cal = read_calibration(a->calibration);
    TrackingOptions o = a->o;
    if (a->positions.size() == 6)
      o.mag_positions_H = {{a->positions[0], a->positions[1], a->positions[2]}, {a->positions[3], a->positions[4], a->positions[5]}};
    if (a->initial.size() == 3) o.initial_N = Eigen::Vector3d(a->initial[0], a->initial[1], a->initial[2]);
    std::vector<Eigen::Vector3d> truth;
    if (!a->truth.empty()) {
      truth = read_tracking_truth(a->truth);
      if (truth.size() != log.rows.size())
        throw InputError(a->truth, 0, 0, fmt::format("{} epochs, the tracking recording has {}", truth.size(), log.rows.size()));
    }
    ReportTracking rt;
    rt.title = log.source;
    rt.truth_N = truth;
    ReportTracking::Series raw_series{"raw (no correction)", {}, {}}, cal_series{"calibrated", {}, {}};
    std::string out = "epoch,north_m,east_m,down_m,range_m,azimuth_deg,pitch_deg,roll_deg,residual_nT,quality\n";
    std::size_t epoch_col = log.id_names.size();
    for (std::size_t i = 0; i < log.id_names.size(); ++i)
      if (log.id_names[i] == "epoch") epoch_col = i;
    for (std::size_t i = 0; i < log.rows.size(); ++i) {
      const auto& row = log.rows[i];
      Eigen::Vector3d m;
      if (a->moment.size() == 3) m = Eigen::Vector3d(a->moment[0], a->moment[1], a->moment[2]);
      else if (row.coil_moment_N) m = *row.coil_moment_N;
      else throw InputError(a->input, row.line, 1, "no coil moment: give --coil-moment or coil_m_n/e/d columns");
      const CoilFix f = locate_coil(log.triads, row.readings, row.coil, m, cal ? &*cal : nullptr, o);
      if (!a->report.empty()) {
        rt.positions_N.push_back(f.position_N);
        const double range = truth.empty() ? f.range_m : truth[i].norm();
        if (!truth.empty()) {
          cal_series.range_m.push_back(range), cal_series.value_m.push_back((f.position_N - truth[i]).norm());
        }
        if (cal) {
          const CoilFix r = locate_coil(log.triads, row.readings, row.coil, m, nullptr, o);
          raw_series.range_m.push_back(range);
          raw_series.value_m.push_back(truth.empty() ? (f.position_N - r.position_N).norm() : (r.position_N - truth[i]).norm());
        }
      }
      out += fmt::format("{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{}\n",
                         epoch_col < row.ids.size() ? row.ids[epoch_col] : std::to_string(i), f.position_N[0],
                         f.position_N[1], f.position_N[2], f.range_m, rad2deg(f.unit.azimuth), rad2deg(f.unit.pitch),
                         rad2deg(f.unit.roll), f.residual_nT, to_string(f.quality));
    }
    std::vector<std::pair<std::filesystem::path, std::string>> files{{a->output, out}};
    if (!a->report.empty()) {
      if (truth.empty()) {
        rt.value_label = "shift by the correction (m)";
        if (cal) rt.error_vs_range.push_back({"|corrected − raw|", raw_series.range_m, raw_series.value_m});
      } else {
        if (cal) rt.error_vs_range.push_back(raw_series);
        if (cal) cal_series.name = std::string("calibrated (") + to_string(cal->method) + ")";
        rt.error_vs_range.push_back(cal_series);
      }
      ReportInput in;
      in.title = "hddcal tracking report: " + log.source;
      in.generated = generated_line("track");
      in.calibration = cal ? &*cal : nullptr;
      in.tracking = rt;
      files.emplace_back(a->report, report_html(in));
    }
    write_files_atomic(files);
    return 0;
  };
}

}  // namespace hddcal::cli
