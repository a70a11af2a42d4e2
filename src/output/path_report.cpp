#include "hddcal/output/path_report.hpp"

#include "hddcal/navigation/borepath/bore_path.hpp"

#include <fmt/format.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/csv_field.hpp"
#include "hddcal/navigation/horizontal_ellipse.hpp"

namespace hddcal {
namespace {

std::string six(const Eigen::Matrix3d& c) {
  return fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", c(0, 0), c(1, 1), c(2, 2), c(0, 1), c(0, 2), c(1, 2));
}

std::string deviation_columns(const PlanDeviation& d) {
  auto in_sigma = [](double v, double s) { return s > 0 ? fmt::format("{:.3f}", v / s) : std::string(); };
  return fmt::format(",{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{}", d.plan_md_m, d.high_m, d.right_m, d.along_m,
                     d.sigma_high_m, d.sigma_right_m, in_sigma(d.high_m, d.sigma_high_m),
                     in_sigma(d.right_m, d.sigma_right_m));
}

}  // namespace

std::string path_to_csv(const std::vector<BoreStation>& stations, const BorePath& path) {
  const bool plan = !path.deviations.empty();
  const bool fused = path.fused.has_value();
  std::string out = "md,north_m,east_m,tvd_m,nn_m2,ee_m2,vv_m2,ne_m2,nv_m2,ev_m2,ellipse_major_m,ellipse_minor_m,"
                    "ellipse_azimuth_deg,inclination_deg,azimuth_true_deg";
  if (plan) out += ",plan_md_m,high_m,right_m,along_m,sigma_high_m,sigma_right_m,high_in_sigma,right_in_sigma";
  if (fused)
    out += ",survey_north_m,survey_east_m,survey_tvd_m,survey_ellipse_major_m,survey_ellipse_minor_m,"
           "survey_ellipse_azimuth_deg";
  out += "\n";
  const auto& position = path.position_N();
  const auto& covariance = path.covariance_N();
  for (std::size_t k = 0; k < stations.size(); ++k) {
    const auto& p = position[k];
    const HorizontalEllipse e = horizontal_ellipse_95(covariance[k]);
    out += fmt::format("{},{:.4f},{:.4f},{:.4f},{},{:.4f},{:.4f},{:.2f},{:.4f},{:.4f}", stations[k].md_text, p.x(), p.y(),
                       p.z(), six(covariance[k]), e.major_m, e.minor_m, e.azimuth_deg,
                       rad2deg(stations[k].inclination_rad), rad2deg(stations[k].azimuth_rad));
    if (plan) out += deviation_columns(path.deviations[k]);
    if (fused) {
      const auto& q = path.survey.position_N[k];
      const HorizontalEllipse es = horizontal_ellipse_95(path.survey.covariance_N[k]);
      out += fmt::format(",{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.2f}", q.x(), q.y(), q.z(), es.major_m, es.minor_m,
                         es.azimuth_deg);
    }
    out += "\n";
  }
  return out;
}

std::string fix_verdicts_to_csv(const std::vector<PathFix>& fixes, const FusedPath& fused) {
  if (fused.fixes.size() != fixes.size()) throw ArgumentError("fix_verdicts_to_csv: one verdict per fix is needed");
  std::string out = "md,coil_north_m,coil_east_m,coil_tvd_m,used,normalised_residual,chi2_probability,residual_north_m,"
                    "residual_east_m,residual_down_m,residual_sigma_north_m,residual_sigma_east_m,residual_sigma_down_m\n";
  for (std::size_t f = 0; f < fixes.size(); ++f) {
    const FixResult& r = fused.fixes[f];
    const Eigen::Vector3d s = r.residual_covariance_N.diagonal().cwiseMax(0.0).cwiseSqrt();
    out += fmt::format("{},{:.4f},{:.4f},{:.4f},{},{:.3f},{:.3g},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n",
                       csv_field(fixes[f].md_text.empty() ? fmt::format("{:g}", fixes[f].md_m) : fixes[f].md_text),
                       fixes[f].coil_N.x(), fixes[f].coil_N.y(), fixes[f].coil_N.z(), r.used ? 1 : 0, r.normalised,
                       r.chi2_probability, r.residual_N.x(), r.residual_N.y(), r.residual_N.z(), s.x(), s.y(), s.z());
  }
  return out;
}

std::string path_sources_to_csv(const std::vector<BoreStation>& stations, const PathUncertainty& u) {
  if (u.source_covariance.size() != u.sources.size())
    throw ArgumentError("path_sources_to_csv: the path carries no per-source covariance");
  std::string src = "md,source,nn,ee,vv,ne,nv,ev\n";
  for (std::size_t k = 0; k < stations.size(); ++k) {
    for (std::size_t i = 0; i < u.sources.size(); ++i)
      src += fmt::format("{},{},{}\n", csv_field(stations[k].md_text), csv_field(u.sources[i]), six(u.source_covariance[i][k]));
    src += fmt::format("{},TOTAL,{}\n", stations[k].md_text, six(u.covariance_N[k]));
  }
  return src;
}

ReportPath report_path_data(const std::vector<BoreStation>& stations, const BorePath& path, const std::string& title,
                            const std::vector<PathFix>& fixes) {
  ReportPath rp;
  rp.title = title;
  for (const auto& s : stations) rp.md_m.push_back(s.md_m);
  rp.positions_N = path.survey.position_N;
  rp.covariance_N = path.survey.covariance_N;
  rp.plan_N = path.plan_N;
  if (path.plan_N.size() >= 2) {
    const PathLocator plan(path.plan_stations, path.plan_N);
    for (std::size_t k = 0; k < path.survey.position_N.size(); ++k) {
      rp.plan_deviation.push_back(deviation_from_plan(plan, path.survey.position_N[k], path.survey.covariance_N[k]));
      if (path.fused)
        rp.fused_plan_deviation.push_back(deviation_from_plan(plan, path.fused->position_N[k], path.fused->covariance_N[k]));
    }
  }
  if (path.fused) {
    rp.fused_N = path.fused->position_N;
    rp.fused_covariance_N = path.fused->covariance_N;
    if (fixes.size() != path.fused->fixes.size()) throw ArgumentError("report_path_data: the fixes the path was fused with");
    for (std::size_t f = 0; f < fixes.size(); ++f)
      rp.coils.push_back({fixes[f].md_m, fixes[f].coil_N, path.fused->fixes[f].used, path.fused->fixes[f].normalised});
  }
  return rp;
}

}  // namespace hddcal
