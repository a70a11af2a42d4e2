// Private: covariance from a whitened Jacobian, with a rank check that names what the data
// cannot determine.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hddcal::detail {

/// Keeps the solver's own log lines (glog) off stderr, once per process; every solve calls it.
void silence_solver_logs();

/// Solves `problem` by Levenberg–Marquardt with DENSE_SCHUR, eliminating the blocks of
/// `eliminate` first (per-step nuisance parameters), silent, to tight tolerances.
ceres::Solver::Summary solve_schur(ceres::Problem& problem, const std::vector<double*>& eliminate, int max_iterations);

/// The Jacobian of `problem`'s residuals (loss functions off) with respect to `blocks`, in
/// their tangent spaces and in that order, as a dense matrix.
Eigen::MatrixXd dense_jacobian(ceres::Problem& problem, const std::vector<double*>& blocks);

/// (JᵀJ)⁻¹ for the whitened Jacobian J (columns = tangent parameters, named by `names`).
/// Columns are scaled to unit norm before the eigen-decomposition; an eigenvalue below
/// `rcond` times the largest means a direction the data do not determine: ObservabilityError
/// naming the parameters that make up that direction.
Eigen::MatrixXd covariance_or_throw(const Eigen::MatrixXd& J, const std::vector<std::string>& names,
                                    double rcond = 1e-12);

}  // namespace hddcal::detail
