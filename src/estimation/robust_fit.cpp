#include "estimation/robust_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "estimation/solver.hpp"
#include "hddcal/procedure/coverage.hpp"

namespace hddcal::detail {
namespace {


int solve_checked(FitProblem& problem, const RobustFitOptions& options, const char* what, RobustFit& fit,
                  SolveStage stage) {
  fit.summary = problem.solve(options.max_iterations, stage);
  check_summary(fit.summary, what);
  return static_cast<int>(fit.summary.iterations.size());
}

}  // namespace

void RobustFitOptions::validate() const {
  if (groups.empty()) throw ArgumentError("robust fit: no noise groups");
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const NoiseGroup& g = groups[k];
    if (!std::isfinite(g.given_sigma) || g.given_sigma < 0)
      throw ArgumentError(fmt::format("robust fit: group {}'s σ {} must be finite and ≥ 0 (0: estimated)", k, g.given_sigma));
    if (!std::isfinite(g.typical_sigma) || !(g.typical_sigma > 0))
      throw ArgumentError(fmt::format("robust fit: group {}'s typical σ {} must be > 0", k, g.typical_sigma));
    if (!std::isfinite(g.floor_sigma) || g.floor_sigma < 0)
      throw ArgumentError(fmt::format("robust fit: group {}'s σ floor {} must be ≥ 0", k, g.floor_sigma));
  }
  if (!std::isfinite(huber_sigma) || huber_sigma < 0)
    throw ArgumentError(fmt::format("robust fit: the Huber threshold {} must be ≥ 0 (0: least squares)", huber_sigma));
  if (noise_passes < 0) throw ArgumentError(fmt::format("robust fit: {} noise passes, at least 0", noise_passes));
  if (max_iterations < 1) throw ArgumentError(fmt::format("robust fit: {} iterations, at least 1", max_iterations));
}

NoiseGroup triad_noise_group(TriadKind kind, double given_sigma) {
  return {std::max(given_sigma, 0.0), typical_noise(kind), kSigmaFloorRelative * typical_field(kind)};
}

RobustFitOptions robust_fit_options(const Recording& rec, const MlOptions& o) {
  RobustFitOptions r;
  for (const auto& t : rec.triads)
    r.groups.push_back(triad_noise_group(t.kind, t.kind == TriadKind::Accelerometer ? o.acc_sigma_mg : o.mag_sigma_nT));
  r.huber_sigma = o.huber_sigma;
  r.noise_passes = o.noise_passes;
  r.max_iterations = o.max_iterations;
  r.stop = o.stop;
  return r;
}

RobustFit fit_robustly(FitProblem& problem, const RobustFitOptions& options, const char* what,
                       const std::vector<double>* known_sigma, SolveStage stage) {
  options.validate();
  if (known_sigma && known_sigma->size() != options.groups.size())
    throw ArgumentError(fmt::format("robust fit: {} known σ for {} groups", known_sigma->size(), options.groups.size()));
  RobustFit fit;
  problem.stop = options.stop;
  if (known_sigma) {
    fit.sigma = *known_sigma;
  } else {
    for (const auto& g : options.groups) fit.sigma.push_back(g.given_sigma > 0 ? g.given_sigma : g.typical_sigma);
  }
  const bool estimate_noise =
      !known_sigma && std::any_of(options.groups.begin(), options.groups.end(), [](const NoiseGroup& g) {
        return g.given_sigma <= 0;
      });
  // Pass 0 in plain least squares when the noise is to be estimated: its σ is only a default,
  // so a threshold in σ units would mean little; the robust loss starts once σ is estimated.
  // Every solve but the last of the noise passes only gives σ and starts the next one: looser
  // tolerances (SolveStage), the plain least-squares start the loosest.
  const int passes = estimate_noise ? std::max(1, options.noise_passes) : 0;
  problem.build(fit.sigma, {estimate_noise ? 0.0 : options.huber_sigma, {}});
  fit.iterations = solve_checked(problem, options, what, fit, passes > 0 ? SolveStage::Start : stage);
  for (int pass = 0; pass < passes; ++pass) {
    reestimate_sigmas(fit.sigma, options, problem.step_residual_norms(), problem.num_residuals(),
                      problem.num_parameters());
    problem.build(fit.sigma, {options.huber_sigma, {}});
    fit.iterations +=
        solve_checked(problem, options, what, fit, pass + 1 < passes ? SolveStage::Intermediate : SolveStage::Final);
  }
  // Gross outliers (beyond kRejectSigma): one more solve with them all but rejected.
  if (options.huber_sigma > 0) fit.rejected = gross_outliers(problem.step_residual_norms());
  if (!fit.rejected.empty()) {
    problem.build(fit.sigma, {options.huber_sigma, fit.rejected});
    fit.iterations += solve_checked(problem, options, what, fit, known_sigma ? stage : SolveStage::Final);
  }
  return fit;
}

std::unique_ptr<ceres::Problem> new_problem(std::unique_ptr<ceres::Problem> old, ceres::EvaluationCallback* callback) {
  old.reset();
  ceres::Problem::Options options;
  options.enable_fast_removal = false;
  options.evaluation_callback = callback;
  return std::make_unique<ceres::Problem>(options);
}

void reestimate_sigmas(std::vector<double>& sigma, const RobustFitOptions& o, const StepNorms& norms,
                       std::size_t n_residuals, std::size_t n_parameters) {
  const auto ssr = inlier_ssr(norms, kOutlierSigma);
  const double n = static_cast<double>(n_residuals);
  const double dof_scale = n / std::max(n - static_cast<double>(n_parameters), 1.0);
  for (std::size_t k = 0; k < sigma.size() && k < o.groups.size() && k < ssr.size(); ++k) {
    if (o.groups[k].given_sigma > 0 || ssr[k].second == 0) continue;
    const double est = sigma[k] * std::sqrt(ssr[k].first / (3.0 * ssr[k].second) * dof_scale);
    sigma[k] = std::max(est, o.groups[k].floor_sigma);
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

ceres::LossFunction* block_loss(const LossSettings& loss, std::size_t step, std::size_t triad) {
  return block_loss(loss.huber_sigma, !loss.rejected.empty() && loss.rejected[step][triad]);
}

Rejected gross_outliers(const StepNorms& norms) {
  Rejected r(norms.size());
  bool any = false;
  for (std::size_t i = 0; i < norms.size(); ++i)
    for (double n : norms[i]) r[i].push_back(n > kRejectSigma), any |= n > kRejectSigma;
  return any ? r : Rejected{};
}

void add_step_fits(Calibration& cal, const Recording& rec, const StepNorms& norms,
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
      cal.flags.push_back({FlagCode::OutlierStep,
                           fmt::format("{}{}{} step {}{}: {} residual {:.1f}σ, weight {:.2g}{}; was the unit settled?",
                                       to_string(s.rotation), s.group.empty() ? "" : " ", s.group, s.index,
                                       s.line ? fmt::format(" (line {})", s.line) : "", rec.triads[worst].name,
                                       f.residual_sigma, f.weight, was_rejected ? " (rejected)" : "")});
    cal.step_fits.push_back(f);
  }
}

std::vector<std::pair<double, int>> inlier_ssr(const StepNorms& norms, double exclude_sigma) {
  std::vector<std::pair<double, int>> out(norms.empty() ? 0 : norms.front().size(), {0.0, 0});
  for (const auto& step : norms)
    for (std::size_t k = 0; k < step.size(); ++k)
      if (step[k] <= exclude_sigma) out[k].first += step[k] * step[k], out[k].second += 1;
  return out;
}

void assign_triad_covariances(Calibration& cal, const Eigen::MatrixXd& cov, const std::vector<Column>& columns,
                              bool scalar) {
  // Column of each (quantity, triad, component) the triad results need; −1 where not free.
  auto column_of = [&](Quantity q, std::size_t k, int c) -> Eigen::Index {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i].id == ParameterId{q, static_cast<int>(k), c}) return static_cast<Eigen::Index>(i);
    return -1;
  };
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    std::array<Eigen::Index, 6> col{};
    for (int i = 0; i < 3; ++i) {
      col[static_cast<std::size_t>(i)] = column_of(Quantity::Misalignment, k, i);
      col[static_cast<std::size_t>(i + 3)] = column_of(Quantity::Offset, k, i);
    }
    Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
    for (int r = 0; r < 6; ++r)
      for (int s = 0; s < 6; ++s)
        if (col[static_cast<std::size_t>(r)] >= 0 && col[static_cast<std::size_t>(s)] >= 0)
          c(r, s) = cov(col[static_cast<std::size_t>(r)], col[static_cast<std::size_t>(s)]);
    cal.triads[k].covariance = c;
    if (scalar) {
      Eigen::Matrix<double, 6, 1> sk = Eigen::Matrix<double, 6, 1>::Zero();
      for (int i = 0; i < 6; ++i)
        if (const Eigen::Index a = column_of(Quantity::Scalar, k, i); a >= 0) sk[i] = std::sqrt(cov(a, a));
      cal.triads[k].scalar_sigma = sk;
    }
  }
}

TriadCalibration triad_result(const Triad& triad, const double* angles, const double* offset, const double* field_W,
                              double residual_rms, double noise_sigma) {
  TriadCalibration t;
  t.triad = triad;
  for (int a = 0; a < 3; ++a) t.angles_rad[a] = wrap_pi(angles[a]);
  t.offset = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  t.field_W = Eigen::Vector3d(field_W[0], field_W[1], field_W[2]);
  t.residual_rms = residual_rms;
  t.noise_sigma = noise_sigma;
  return t;
}

std::string parameter_label(const ParameterId& id, const Recording& rec) {
  const std::string component = component_name(id.quantity, id.component);
  switch (id.quantity) {
    case Quantity::Misalignment:
    case Quantity::Offset:
    case Quantity::Scalar:
    case Quantity::Field:
    case Quantity::Nonlinearity:
    case Quantity::StaticOffset:
      return fmt::format("{} {} ({})", rec.triads.at(static_cast<std::size_t>(id.owner)).name, to_string(id.quantity),
                         component);
    case Quantity::Pointing:
      return fmt::format("roll group {} pointing ({})", roll_groups(rec).at(static_cast<std::size_t>(id.owner)),
                         component);
    case Quantity::TurnStart: return fmt::format("azimuth turn start ({})", component);
    case Quantity::TurntableTilt: return fmt::format("turntable tilt ({})", component);
    case Quantity::StepAngle:
    case Quantity::StepOrientation: {
      const Step& s = rec.steps.at(static_cast<std::size_t>(id.owner));
      const std::string step = fmt::format("{}{}{} step {}", to_string(s.rotation), s.group.empty() ? "" : " ",
                                           s.group, s.index);
      return id.quantity == Quantity::StepAngle ? step + " angle" : fmt::format("{} orientation ({})", step, component);
    }
  }
  return "?";
}

std::vector<std::string> labels(const std::vector<Column>& columns) {
  std::vector<std::string> out;
  for (const auto& c : columns) out.push_back(c.label);
  return out;
}

GlobalCovariance global_covariance(FitProblem& problem) {
  GlobalCovariance out;
  std::vector<double*> global, shots;
  std::vector<std::string> global_names;
  std::vector<std::vector<std::string>> shot_names;
  for (auto& b : problem.free_blocks()) {
    out.num_parameters += b.columns.size();
    const bool per_shot = is_per_shot(b.columns.front().id.quantity);
    if (!per_shot && !shots.empty()) throw ArgumentError("global_covariance: per-shot blocks must come last");
    if (per_shot) {
      shots.push_back(b.ptr);
      shot_names.push_back(labels(b.columns));
    } else {
      global.push_back(b.ptr);
      for (auto& c : b.columns) global_names.push_back(c.label), out.columns.push_back(std::move(c));
    }
  }
  out.covariance = schur_covariance_or_throw(problem.problem(), global, global_names, shots, shot_names);
  return out;
}

void flag_convergence(Calibration& cal, const ceres::Solver::Summary& summary) {
  if (summary.termination_type != ceres::CONVERGENCE)
    cal.flags.push_back({FlagCode::NotConverged, "the solver stopped before convergence: " + summary.message});
}

}  // namespace hddcal::detail
