#include "estimation/solver.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <numeric>

#include <glog/logging.h>

#include <mutex>
#include <thread>

#include "hddcal/core/errors.hpp"

namespace hddcal::detail {

namespace {

/// Ceres aborts the process (a CHECK) on a parameter block its problem does not hold: one whose
/// every residual was left out. Refused here as a typed error instead.
void check_blocks(const ceres::Problem& problem, const std::vector<double*>& blocks) {
  for (std::size_t i = 0; i < blocks.size(); ++i)
    if (!problem.HasParameterBlock(blocks[i]))
      throw ObservabilityError(fmt::format(
          "no data left to determine parameter block {} of {} (every reading that involves it was rejected)", i + 1,
          blocks.size()));
}

}  // namespace

Eigen::MatrixXd dense_jacobian(ceres::Problem& problem, const std::vector<double*>& blocks) {
  check_blocks(problem, blocks);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = false;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int i = crs.rows[r]; i < crs.rows[r + 1]; ++i) J(r, crs.cols[i]) = crs.values[i];
  return J;
}

namespace {

/// From this many residual blocks on (about 600 static shots of a 3-triad unit), solves use
/// every core.
constexpr int kParallelResidualBlocks = 2000;
/// What ends a solve of one SolveStage: Ceres' relative tolerances (function: cost change,
/// gradient, parameter step) and, for the robust solves, a cost decrease of an accepted step.
struct StageEnds {
  double function, gradient, parameter;
  /// Absolute, 0 = none. The cost is ½χ² of the whitened residuals, so a Gauss–Newton step
  /// that lowers it by ΔC moved the parameters by about √(2ΔC) in the Mahalanobis norm of
  /// their covariance: 0.14 σ for the intermediate solve, whose solution only gives σ and the
  /// next start, and 4.5·10⁻⁴ σ for the final one, after which the steps keep shrinking by ~30×
  /// each (the robust loss makes the convergence linear). It spares the extra step that a
  /// relative tolerance needs to see the convergence (Ceres tests it on a candidate step, then
  /// discards that step).
  double cost_change;
};

constexpr StageEnds stage_ends(SolveStage stage) {
  switch (stage) {
    case SolveStage::Start: return {1e-5, 1e-7, 1e-7, 0.0};
    case SolveStage::Intermediate: return {1e-7, 1e-9, 1e-9, 1e-2};
    case SolveStage::Final: return {1e-11, 1e-16, 1e-13, 1e-7};
    case SolveStage::Converged: break;
  }
  return {1e-15, 1e-15, 1e-15, 0.0};
}

/// Ends a solve once an accepted step lowered the cost by no more than `cost_change`.
class SmallStepStop final : public ceres::IterationCallback {
 public:
  explicit SmallStepStop(double cost_change) : cost_change_(cost_change) {}
  double cost_change() const { return cost_change_; }
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    const bool small = it.iteration > 0 && it.step_is_successful && it.cost_change >= 0 && it.cost_change <= cost_change_;
    return small ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double cost_change_;
};

/// The smallest reciprocal condition estimate of the column-scaled information that is
/// inverted by Cholesky without the eigen-decomposition's rank check (see inverse_or_throw).
constexpr double kCholeskyRcond = 1e-6;

/// The parameters of the weakest direction `v`, largest share first (up to four).
std::string weakest_direction(const Eigen::VectorXd& v, const std::vector<std::string>& names) {
  std::vector<Eigen::Index> order(static_cast<std::size_t>(v.size()));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return std::abs(v[a]) > std::abs(v[b]); });
  std::string list;
  for (std::size_t i = 0; i < order.size() && i < 4; ++i) {
    if (std::abs(v[order[i]]) < 0.2) break;
    list += (list.empty() ? "" : ", ") + names[static_cast<std::size_t>(order[i])];
  }
  return list;
}

/// (D F D)⁻¹ scaled back, D = diag(1/scale): the inverse of the information F whose columns
/// have the norms `scale`, with the rank check.
Eigen::MatrixXd inverse_or_throw(const Eigen::MatrixXd& F, const Eigen::VectorXd& scale,
                                 const std::vector<std::string>& names, double rcond) {
  for (Eigen::Index c = 0; c < scale.size(); ++c)
    if (scale[c] == 0.0)
      throw ObservabilityError(fmt::format("the recording cannot determine the {}: no reading depends on it",
                                           names[static_cast<std::size_t>(c)]));
  const Eigen::MatrixXd Fs = scale.cwiseInverse().asDiagonal() * F * scale.cwiseInverse().asDiagonal();
  // A well-conditioned information is inverted by Cholesky: its reciprocal condition
  // estimate (1-norm) this far above `rcond` means λmin/λmax ≥ rcond₁/n passes the check below
  // by orders of magnitude. Anything else takes the eigen-decomposition, which names the
  // weakest direction.
  const Eigen::LLT<Eigen::MatrixXd> llt(Fs);
  if (llt.info() == Eigen::Success && llt.rcond() > kCholeskyRcond) {
    const Eigen::MatrixXd inv = llt.solve(Eigen::MatrixXd::Identity(Fs.rows(), Fs.cols()));
    return scale.cwiseInverse().asDiagonal() * inv * scale.cwiseInverse().asDiagonal();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Fs);
  const Eigen::VectorXd& ev = es.eigenvalues();  // ascending
  const Eigen::Index n = ev.size();
  if (ev[0] <= rcond * ev[n - 1])
    throw ObservabilityError(fmt::format(
        "the recording cannot determine {} (the Fisher information is singular along them: "
        "reciprocal condition {:.1e}); add the rotation or steps that move them",
        weakest_direction(es.eigenvectors().col(0), names), ev[0] / ev[n - 1]));
  const Eigen::MatrixXd inv = es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  return scale.cwiseInverse().asDiagonal() * inv * scale.cwiseInverse().asDiagonal();
}

}  // namespace

Eigen::MatrixXd covariance_or_throw(const Eigen::MatrixXd& J, const std::vector<std::string>& names,
                                    double rcond) {
  const Eigen::VectorXd scale = J.colwise().norm().transpose();
  return inverse_or_throw(J.transpose() * J, scale, names, rcond);
}

Eigen::MatrixXd schur_covariance_or_throw(ceres::Problem& problem, const std::vector<double*>& global,
                                          const std::vector<std::string>& global_names,
                                          const std::vector<double*>& shots,
                                          const std::vector<std::vector<std::string>>& shot_names,
                                          double rcond) {
  std::vector<double*> blocks = global;
  blocks.insert(blocks.end(), shots.begin(), shots.end());
  check_blocks(problem, blocks);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = false;
  ceres::CRSMatrix J;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &J);
  const auto ng = static_cast<Eigen::Index>(global_names.size());
  // Shot of every column beyond the global ones, and each shot's first column.
  std::vector<int> shot_of_col, first_col;
  for (std::size_t s = 0; s < shots.size(); ++s) {
    first_col.push_back(static_cast<int>(ng + static_cast<Eigen::Index>(shot_of_col.size())));
    shot_of_col.insert(shot_of_col.end(), shot_names[s].size(), static_cast<int>(s));
  }
  if (J.num_cols != ng + static_cast<Eigen::Index>(shot_of_col.size()))
    throw ArgumentError("schur_covariance: the names do not match the blocks' tangent sizes");
  // The global columns of every row, dense (rows × ng), and the rows of each shot (a row
  // touches the columns of one shot at most).
  Eigen::MatrixXd Jg = Eigen::MatrixXd::Zero(J.num_rows, ng);
  std::vector<std::vector<int>> rows_of(shots.size());
  for (int r = 0; r < J.num_rows; ++r) {
    int shot = -1;
    for (int i = J.rows[r]; i < J.rows[r + 1]; ++i) {
      if (J.cols[i] < ng) Jg(r, J.cols[i]) = J.values[i];
      else shot = shot_of_col[static_cast<std::size_t>(J.cols[i] - ng)];
    }
    if (shot >= 0) rows_of[static_cast<std::size_t>(shot)].push_back(r);
  }
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(ng, ng);
  S.selfadjointView<Eigen::Lower>().rankUpdate(Jg.transpose());  // F_gg
  const Eigen::VectorXd scale = S.diagonal().cwiseSqrt();       // the global columns' norms
  // Eliminate each shot: S −= F_gs F_ss⁻¹ F_sg.
  Eigen::VectorXd f_gs(ng);
  for (std::size_t s = 0; s < shots.size(); ++s) {
    const auto k = static_cast<Eigen::Index>(shot_names[s].size());
    const auto& rows = rows_of[s];
    if (k == 1) {
      // One column b: F_gs = Jgᵀ b, F_ss = |b|², and the rank check of inverse_or_throw reduces
      // to b ≠ 0.
      f_gs.setZero();
      double f_ss = 0.0;
      for (int r : rows)
        for (int i = J.rows[r]; i < J.rows[r + 1]; ++i)
          if (J.cols[i] >= ng) f_gs += J.values[i] * Jg.row(r).transpose(), f_ss += J.values[i] * J.values[i];
      if (f_ss > 0.0) {
        S.selfadjointView<Eigen::Lower>().rankUpdate(f_gs, -1.0 / f_ss);
        continue;
      }
    }
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(rows.size()), k);
    for (std::size_t q = 0; q < rows.size(); ++q)
      for (int i = J.rows[rows[q]]; i < J.rows[rows[q] + 1]; ++i)
        if (J.cols[i] >= ng) B(static_cast<Eigen::Index>(q), J.cols[i] - first_col[s]) = J.values[i];
    const Eigen::MatrixXd Fgs = Jg(rows, Eigen::all).transpose() * B;
    const Eigen::MatrixXd Fss_inv = inverse_or_throw(B.transpose() * B, B.colwise().norm().transpose(), shot_names[s], rcond);
    S.triangularView<Eigen::Lower>() -= Fgs * Fss_inv * Fgs.transpose();
  }
  S = S.selfadjointView<Eigen::Lower>();
  return inverse_or_throw(S, scale, global_names, rcond);
}

namespace {
/// Ends a solve when the caller's stop flag turns true.
class StopFlag final : public ceres::IterationCallback {
 public:
  explicit StopFlag(const std::atomic<bool>* stop) : stop_(stop) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return stop_->load(std::memory_order_relaxed) ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* stop_;
};
}  // namespace

ceres::Solver::Summary solve_schur(ceres::Problem& problem, const std::vector<double*>& eliminate, int max_iterations,
                                   SolveStage stage, const std::atomic<bool>* stop) {
  if (stop && stop->load(std::memory_order_relaxed)) throw Interrupted();
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_SCHUR;
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (double* b : eliminate) ordering->AddElementToGroup(b, 0);
  std::vector<double*> all;
  problem.GetParameterBlocks(&all);
  for (double* b : all)
    if (ordering->GroupId(b) < 0) ordering->AddElementToGroup(b, 1);
  o.linear_solver_ordering = ordering;
  o.max_num_iterations = max_iterations;
  // With these ends every angle and offset sits within 5.5·10⁻⁴ σ of the solution with all
  // tolerances at 1e-15 and the noise σ within 2.3·10⁻⁴ of it (paper-unit; unit-b 3.7·10⁻⁵ σ),
  // in 8 LM steps and 9 linear solves over the three solves (11 recorded iterations; 60 with
  // every tolerance at 1e-15).
  const StageEnds ends = stage_ends(stage);
  o.function_tolerance = ends.function;
  o.gradient_tolerance = ends.gradient;
  o.parameter_tolerance = ends.parameter;
  // Large recordings (segmented logs, long tumbles) use both cores; the standard procedure stays
  // on one, which keeps it bit-for-bit reproducible and leaves the cores to the Monte Carlo.
  o.num_threads = problem.NumResidualBlocks() >= kParallelResidualBlocks
                      ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))
                      : 1;
  SmallStepStop small_step(ends.cost_change);
  if (ends.cost_change > 0) o.callbacks.push_back(&small_step);
  StopFlag stop_flag(stop);
  if (stop) o.callbacks.push_back(&stop_flag);
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  if (stop && stop->load(std::memory_order_relaxed)) throw Interrupted();
  if (summary.termination_type == ceres::USER_SUCCESS) {  // only SmallStepStop ends a solve so
    summary.termination_type = ceres::CONVERGENCE;
    summary.message = fmt::format("Cost change of the last step {:e} <= {:e}", summary.iterations.back().cost_change,
                                  small_step.cost_change());
  }
  return summary;
}

}  // namespace hddcal::detail
