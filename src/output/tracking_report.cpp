#include "hddcal/output/tracking_report.hpp"

#include <fmt/format.h>

#include <cmath>

#include "hddcal/core/rotation.hpp"
#include "hddcal/io/csv_field.hpp"

namespace hddcal {

std::string tracking_to_csv(const TrackRun& run) {
  using namespace tracking_column;
  std::string out = fmt::format(
      "{},north_m,east_m,down_m,{},{},{},{},{},sigma_north_m,sigma_east_m,sigma_down_m,cov_ne_m2,cov_nd_m2,cov_ed_m2,"
      "{},{},{},{},{},quality_detail",
      kEpoch, kRange, kAzimuth, kPitch, kRoll, kResidual, kEllipseMajor, kEllipseMinor, kEllipseAzimuth, kSnr, kQuality);
  const bool thermal = !run.epochs.empty() && run.epochs.front().thermal != ThermalStatus::None;
  out += run.from_log ? fmt::format(",{},{}", kSamples, kFrequency) : "";
  out += thermal ? fmt::format(",{}\n", kThermal) : "\n";
  for (const auto& e : run.epochs) {
    const CoilFix& f = e.fix;
    // Positions to the µm, σ and covariances to ten significant digits: a covariance read back
    // stays positive definite however small (the closest fixes, the best, have the smallest).
    out += fmt::format("{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6g}", e.epoch, f.position_N[0],
                       f.position_N[1], f.position_N[2], f.range_m, rad2deg(f.unit.azimuth), rad2deg(f.unit.pitch),
                       rad2deg(f.unit.roll), f.residual_nT);
    if (e.uncertainty) {
      const FixUncertainty& u = *e.uncertainty;
      const Eigen::Matrix3d& c = u.covariance_N;
      out += fmt::format(",{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.6g},{:.6g},{:.4f},{:.4g},{}", u.sigma_N[0],
                         u.sigma_N[1], u.sigma_N[2], c(0, 1), c(0, 2), c(1, 2), u.ellipse_major_m, u.ellipse_minor_m,
                         u.ellipse_azimuth_deg, u.snr, e.quality.reasons());
    } else {
      out += ",,,,,,,,,," + e.quality.reasons();
    }
    out += ',';
    out += csv_field(e.quality.detail());
    if (run.from_log) out += fmt::format(",{},{}", e.samples, e.frequency_hz > 0 ? fmt::format("{:.5f}", e.frequency_hz) : "");
    out += thermal ? fmt::format(",{}\n", to_string(e.thermal)) : "\n";
  }
  return out;
}

ReportTracking tracking_report_data(const TrackRun& run, const std::vector<Eigen::Vector3d>& truth_N,
                                    const std::string& calibrated_name) {
  ReportTracking rt;
  rt.title = run.source;
  rt.truth_N = truth_N;
  const bool truth = !truth_N.empty();
  ReportTracking::Series raw{"raw (no correction)", {}, {}}, calibrated{calibrated_name, {}, {}};
  bool have_raw = false;
  for (std::size_t i = 0; i < run.epochs.size(); ++i) {
    const TrackedEpoch& e = run.epochs[i];
    rt.positions_N.push_back(e.fix.position_N);
    if (e.uncertainty) rt.covariance_N.push_back(e.uncertainty->covariance_N);
    const double range = truth ? truth_N[i].norm() : e.fix.range_m;
    if (truth) {
      calibrated.range_m.push_back(range), calibrated.value_m.push_back((e.fix.position_N - truth_N[i]).norm());
      if (e.uncertainty) calibrated.sigma_m.push_back(std::sqrt(e.uncertainty->covariance_N.trace()));
    }
    if (e.raw) {
      have_raw = true;
      raw.range_m.push_back(range);
      raw.value_m.push_back(truth ? (e.raw->position_N - truth_N[i]).norm() : (e.fix.position_N - e.raw->position_N).norm());
    }
  }
  if (!truth) {
    rt.value_label = "shift by the correction (m)";
    if (have_raw) rt.error_vs_range.push_back({"|corrected − raw|", raw.range_m, raw.value_m});
  } else {
    if (have_raw) rt.error_vs_range.push_back(raw);
    rt.error_vs_range.push_back(calibrated);
  }
  return rt;
}

}  // namespace hddcal
