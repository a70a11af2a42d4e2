#include "estimation/solver.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <numeric>

#include <glog/logging.h>

#include <mutex>

#include "hddcal/core/errors.hpp"

namespace hddcal::detail {

Eigen::MatrixXd dense_jacobian(ceres::Problem& problem, const std::vector<double*>& blocks) {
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

Eigen::MatrixXd covariance_or_throw(const Eigen::MatrixXd& J, const std::vector<std::string>& names,
                                    double rcond) {
  const Eigen::Index n = J.cols();
  Eigen::VectorXd scale = J.colwise().norm().transpose();
  for (Eigen::Index c = 0; c < n; ++c)
    if (scale[c] == 0.0) {
      throw ObservabilityError(fmt::format("the recording cannot determine the {}: no reading depends on it",
                                           names[static_cast<std::size_t>(c)]));
    }
  const Eigen::MatrixXd Js = J * scale.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd F = Js.transpose() * Js;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(F);
  const Eigen::VectorXd& ev = es.eigenvalues();  // ascending
  const double limit = rcond * ev[n - 1];
  if (ev[0] <= limit) {
    // Name the parameters of the weakest direction, largest share first.
    const Eigen::VectorXd v = es.eigenvectors().col(0);
    std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return std::abs(v[a]) > std::abs(v[b]); });
    std::string list;
    for (std::size_t i = 0; i < order.size() && i < 4; ++i) {
      if (std::abs(v[order[i]]) < 0.2) break;
      list += (list.empty() ? "" : ", ") + names[static_cast<std::size_t>(order[i])];
    }
    throw ObservabilityError(fmt::format(
        "the recording cannot determine {} (the Fisher information is singular along them: "
        "reciprocal condition {:.1e}); add the rotation or steps that move them",
        list, ev[0] / ev[n - 1]));
  }
  const Eigen::MatrixXd inv = es.eigenvectors() * ev.cwiseInverse().asDiagonal() *
                              es.eigenvectors().transpose();
  return scale.cwiseInverse().asDiagonal() * inv * scale.cwiseInverse().asDiagonal();
}

void silence_solver_logs() {
  static std::once_flag once;
  // Ceres reports through glog, to stderr by default; the library never prints (its errors
  // are thrown), so only fatal messages (a failed internal check, then abort) remain.
  std::call_once(once, [] {
    FLAGS_minloglevel = google::GLOG_FATAL;
    FLAGS_stderrthreshold = google::GLOG_FATAL;
    FLAGS_logtostderr = false;
  });
}

ceres::Solver::Summary solve_schur(ceres::Problem& problem, const std::vector<double*>& eliminate, int max_iterations) {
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
  o.function_tolerance = 1e-15;
  o.gradient_tolerance = 1e-16;
  o.parameter_tolerance = 1e-13;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  silence_solver_logs();
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  return summary;
}

}  // namespace hddcal::detail
