// Internal, shared with the layers above (navigation's interference fit; Ceres types, so never
// public): covariance from a whitened Jacobian, with a rank check that names what the data
// cannot determine.
#pragma once

#include <ceres/ceres.h>

#include <atomic>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hddcal::detail {

/// How far a solve of the robust-fit sequence goes (solver.cpp gives the numbers).
enum class SolveStage {
  /// The plain least-squares start whose residuals only give the noise σ: relative cost change
  /// 1e-5. Its cost is stationary at the solution, so σ is then within ~1e-6 of the converged
  /// value.
  Start,
  /// A robust solve whose solution only gives σ and starts the next one: it ends on an
  /// accepted step that lowered the cost (½χ²) by ≤ 1e-2, or a relative change of 1e-7.
  Intermediate,
  /// The result: an accepted step lowering the cost by ≤ 1e-7, or a relative change of 1e-11.
  Final,
  /// To machine precision (every tolerance 1e-15, no cost-decrease end): the reference the
  /// ends above are measured against (tests, studies).
  Converged,
};

/// Solves `problem` by Levenberg–Marquardt with DENSE_SCHUR, eliminating the blocks of
/// `eliminate` first (per-step nuisance parameters), silent, to the tolerances of `stage`.
/// `stop` (may be null) is polled every iteration: Interrupted when it turns true.
ceres::Solver::Summary solve_schur(ceres::Problem& problem, const std::vector<double*>& eliminate, int max_iterations,
                                   SolveStage stage = SolveStage::Final, const std::atomic<bool>* stop = nullptr);

/// The Jacobian of `problem`'s residuals (loss functions off) with respect to `blocks`, in
/// their tangent spaces and in that order, as a dense matrix.
Eigen::MatrixXd dense_jacobian(ceres::Problem& problem, const std::vector<double*>& blocks);

/// (JᵀJ)⁻¹ for the whitened Jacobian J (columns = tangent parameters, named by `names`).
/// Columns are scaled to unit norm before the eigen-decomposition; an eigenvalue below
/// `rcond` times the largest means a direction the data do not determine: ObservabilityError
/// naming the parameters that make up that direction.
Eigen::MatrixXd covariance_or_throw(const Eigen::MatrixXd& J, const std::vector<std::string>& names,
                                    double rcond = 1e-12);

/// The covariance of the `global` blocks of `problem` (residuals whitened, loss off) with every
/// block of `shots` marginalised: F = JᵀJ split into global (g) and per-shot (s) parts, each
/// shot's columns touching only its own residuals, S = F_gg − Σ_shots F_gs F_ss⁻¹ F_sg, and
/// S⁻¹ with the rank check of covariance_or_throw (columns scaled by √F_gg's diagonal).
/// Time and memory are linear in the number of shots. A shot whose own parameters the data do
/// not determine, or a direction of S below `rcond`, throws ObservabilityError naming them.
/// `shot_names[i]` names the tangent columns of shots[i].
Eigen::MatrixXd schur_covariance_or_throw(ceres::Problem& problem, const std::vector<double*>& global,
                                          const std::vector<std::string>& global_names,
                                          const std::vector<double*>& shots,
                                          const std::vector<std::vector<std::string>>& shot_names,
                                          double rcond = 1e-12);

}  // namespace hddcal::detail
