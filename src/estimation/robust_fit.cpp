#include "estimation/robust_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "hddcal/core/errors.hpp"

namespace hddcal::detail {

namespace {
constexpr double kDefaultAccSigma_mg = 1.0;
constexpr double kDefaultMagSigma_nT = 10.0;

double given_sigma(const Triad& t, const MlOptions& o) {
  return t.kind == TriadKind::Accelerometer ? o.acc_sigma_mg : o.mag_sigma_nT;
}
}  // namespace

std::vector<double> initial_sigmas(const Recording& rec, const MlOptions& o) {
  std::vector<double> s;
  for (const auto& t : rec.triads) {
    const double given = given_sigma(t, o);
    s.push_back(given > 0 ? given : (t.kind == TriadKind::Accelerometer ? kDefaultAccSigma_mg : kDefaultMagSigma_nT));
  }
  return s;
}

void reestimate_sigmas(std::vector<double>& sigma, const Recording& rec, const MlOptions& o,
                       const std::vector<std::vector<double>>& norms, std::size_t n_residuals, std::size_t n_parameters) {
  const auto ssr = inlier_ssr(norms, kOutlierSigma);
  const double n = static_cast<double>(n_residuals);
  const double dof_scale = n / std::max(n - static_cast<double>(n_parameters), 1.0);
  for (std::size_t k = 0; k < sigma.size(); ++k) {
    if (given_sigma(rec.triads[k], o) > 0 || ssr[k].second == 0) continue;
    const double est = sigma[k] * std::sqrt(ssr[k].first / (3.0 * ssr[k].second) * dof_scale);
    const double floor = 1e-9 * (rec.triads[k].kind == TriadKind::Accelerometer ? 1000.0 : 50000.0);  // noise-free data
    sigma[k] = std::max(est, floor);
  }
}

void check_summary(const ceres::Solver::Summary& s, const char* what) {
  if (s.termination_type == ceres::FAILURE || !std::isfinite(s.final_cost))
    throw SolverError(std::string("the ") + what + " failed: " + s.message);
}

ceres::LossFunction* block_loss(double huber_sigma, bool rejected) {
  ceres::LossFunction* huber = huber_sigma > 0 ? new ceres::HuberLoss(huber_sigma) : nullptr;
  if (!rejected) return huber;
  return new ceres::ScaledLoss(huber, kRejectedWeight, ceres::TAKE_OWNERSHIP);
}

Rejected gross_outliers(const std::vector<std::vector<double>>& norms) {
  Rejected r(norms.size());
  bool any = false;
  for (std::size_t i = 0; i < norms.size(); ++i)
    for (double n : norms[i]) r[i].push_back(n > kRejectSigma), any |= n > kRejectSigma;
  return any ? r : Rejected{};
}

void add_step_fits(Calibration& cal, const Recording& rec, const std::vector<std::vector<double>>& norms,
                   const std::vector<std::optional<double>>& angle_deg, double huber_sigma, const Rejected& rejected) {
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    const Step& s = rec.steps[i];
    StepFit f;
    f.step = i;
    f.angle_deg = angle_deg[i];
    std::size_t worst = 0;
    for (std::size_t k = 0; k < norms[i].size(); ++k)
      if (norms[i][k] > norms[i][worst]) worst = k;
    f.residual_sigma = norms[i][worst];
    f.weight = huber_sigma > 0 && f.residual_sigma > huber_sigma ? huber_sigma / f.residual_sigma : 1.0;
    const bool was_rejected = !rejected.empty() && rejected[i][worst];
    if (was_rejected) f.weight *= kRejectedWeight;
    f.outlier = f.residual_sigma > kOutlierSigma;
    if (f.outlier)
      cal.flags.push_back({"outlier_step",
                           fmt::format("{}{}{} step {}{}: {} residual {:.1f}σ, weight {:.2g}{}; was the unit settled?",
                                       to_string(s.rotation), s.group.empty() ? "" : " ", s.group, s.index,
                                       s.line ? fmt::format(" (line {})", s.line) : "", rec.triads[worst].name,
                                       f.residual_sigma, f.weight, was_rejected ? " (rejected)" : "")});
    cal.step_fits.push_back(f);
  }
}

std::vector<std::pair<double, int>> inlier_ssr(const std::vector<std::vector<double>>& norms, double exclude_sigma) {
  std::vector<std::pair<double, int>> out(norms.empty() ? 0 : norms.front().size(), {0.0, 0});
  for (const auto& step : norms)
    for (std::size_t k = 0; k < step.size(); ++k)
      if (step[k] <= exclude_sigma) out[k].first += step[k] * step[k], out[k].second += 1;
  return out;
}

}  // namespace hddcal::detail
