// The paper's method (Zikmund & Včelák, eqs. 3 and 6, errata of conventions.md fixed).
// Interpretations are documented in docs/model.md, "The paper's method".
#include "hddcal/estimation/paper_calibrator.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "estimation/estimators.hpp"
#include "estimation/solver.hpp"
#include "hddcal/core/parameter_id.hpp"

namespace hddcal {
namespace {

/// Floor of the criteria's scatter that whitens the Jacobian (noise-free data give 0).
constexpr double kMinCriteriaScatter = 1e-12;

/// The criteria of one triad, with c = Cᵀ(m − o) the corrected reading (housing frame):
///   accelerometer (eq. 3, with the erratum's y criterion):
///     roll steps:     c_x = 0
///     azimuth steps:  c_x = 0, c_y = 0
///     all steps:      |m − o| − mean|m − o| = 0        (stdev(norm(A)), per step)
///   magnetometer (eq. 6, erratum: z in the third criterion):
///     roll steps:     c_x = 0
///     all steps:      |m − o| − mean|m − o| = 0        (stdev(norm(M)), per step)
///     azimuth steps:  c_z − mean(c_z) = 0               (stdev of z, per step)
///     azimuth turn:   √N · mean(c_x) = 0                ("the offset of the x axis ... zero")
struct PaperCriteria {
  std::vector<Eigen::Vector3d> roll, azimuth;
  bool accelerometer;

  int num_residuals() const {
    const int nr = static_cast<int>(roll.size()), na = static_cast<int>(azimuth.size());
    return accelerometer ? nr + 2 * na + nr + na : nr + (nr + na) + na + 1;
  }

  template <typename T>
  bool operator()(const T* angles, const T* offset, T* r) const {
    const Matrix3<T> Ct = misalignment_matrix(angles[0], angles[1], angles[2]).transpose();
    const Vector3<T> o(offset[0], offset[1], offset[2]);
    std::vector<T> norms;
    int i = 0;
    for (const auto& m : roll) {
      const Vector3<T> d = m.cast<T>() - o;
      r[i++] = (Ct * d)[0];
      norms.push_back(d.norm());
    }
    T zsum(0), xsum(0);
    std::vector<T> z;
    for (const auto& m : azimuth) {
      const Vector3<T> d = m.cast<T>() - o;
      const Vector3<T> c = Ct * d;
      if (accelerometer) {
        r[i++] = c[0];
        r[i++] = c[1];
      } else {
        z.push_back(c[2]);
        zsum += c[2];
        xsum += c[0];
      }
      norms.push_back(d.norm());
    }
    T mean(0);
    for (const auto& n : norms) mean += n;
    mean /= T(static_cast<double>(norms.size()));
    for (const auto& n : norms) r[i++] = n - mean;
    if (!accelerometer) {
      const T na(static_cast<double>(azimuth.size()));
      for (const auto& v : z) r[i++] = v - zsum / na;
      r[i++] = xsum / sqrt(na);
    }
    return true;
  }
};

/// The solver's settings for one triad's criteria: tight tolerances, silent.
ceres::Solver::Options paper_solver_options(const PaperOptions& options) {
  ceres::Solver::Options o;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = options.max_iterations;
  o.function_tolerance = 1e-15;
  o.gradient_tolerance = 1e-16;
  o.parameter_tolerance = 1e-13;
  o.logging_type = ceres::SILENT;
  return o;
}

/// Fits triad k to its criteria and adds it to `cal`.
void calibrate_triad(Calibration& cal, const Recording& rec, std::size_t k, const PaperOptions& options) {
  auto* criteria = new PaperCriteria;
  criteria->accelerometer = rec.triads[k].kind == TriadKind::Accelerometer;
  for (auto i : rec.steps_of(StepKind::Roll)) criteria->roll.push_back(rec.steps[i].readings[k]);
  for (auto i : rec.steps_of(StepKind::Azimuth)) criteria->azimuth.push_back(rec.steps[i].readings[k]);
  const int nres = criteria->num_residuals();
  std::array<double, 3> angles{0, 0, 0}, offset{0, 0, 0};
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PaperCriteria, ceres::DYNAMIC, 3, 3>(criteria, nres),
                           nullptr, angles.data(), offset.data());
  ceres::Solver::Summary summary;
  ceres::Solve(paper_solver_options(options), &problem, &summary);
  if (summary.termination_type == ceres::FAILURE || !std::isfinite(summary.final_cost))
    throw SolverError(fmt::format("the paper fit of {} failed: {}", rec.triads[k].name, summary.message));
  cal.solver.iterations += static_cast<int>(summary.iterations.size());
  cal.solver.final_cost += summary.final_cost;
  cal.solver.initial_cost += summary.initial_cost;
  cal.solver.converged = cal.solver.converged && summary.termination_type == ceres::CONVERGENCE;
  cal.solver.termination = summary.message;
  cal.solver.residuals += static_cast<std::size_t>(nres);
  cal.solver.parameters += 6;

  TriadCalibration t;
  t.triad = rec.triads[k];
  t.angles_rad = Eigen::Vector3d(wrap_pi(angles[0]), wrap_pi(angles[1]), wrap_pi(angles[2]));
  t.offset = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  // The criteria's residual scatter stands in for the noise: s² = SSR / (n − 6).
  const double s2 = 2.0 * summary.final_cost / std::max(1, nres - 6);
  t.residual_rms = std::sqrt(2.0 * summary.final_cost / nres);
  t.noise_sigma = std::sqrt(s2);
  if (options.compute_covariance) {
    const double s = std::max(std::sqrt(s2), kMinCriteriaScatter);
    const Eigen::MatrixXd J = detail::dense_jacobian(problem, {angles.data(), offset.data()}) / s;
    std::vector<std::string> names;
    for (Quantity q : {Quantity::Misalignment, Quantity::Offset})
      for (int c = 0; c < 3; ++c)
        names.push_back(fmt::format("{} {} ({})", rec.triads[k].name, to_string(q), component_name(q, c)));
    t.covariance = detail::covariance_or_throw(J, names);
  }
  if (summary.termination_type != ceres::CONVERGENCE)
    cal.flags.push_back({FlagCode::NotConverged, fmt::format("{}: the solver stopped before convergence: {}",
                                                      rec.triads[k].name, summary.message)});
  cal.triads.push_back(t);
}

}  // namespace

void PaperOptions::validate() const {
  if (max_iterations < 1) throw ArgumentError("at least one solver iteration is needed");
  if (coverage.min_steps < 1) throw ArgumentError("the fewest steps must be at least 1");
  if (!(coverage.max_gap_deg > 0 && coverage.max_gap_deg <= 360)) throw ArgumentError("the largest gap must lie in (0°, 360°]");
}

Calibration calibrate_paper(const Recording& rec, const PaperOptions& options) {
  options.validate();
  check_coverage(rec, options.coverage);
  Calibration cal;
  cal.method = Method::Paper;
  for (std::size_t k = 0; k < rec.triads.size(); ++k) calibrate_triad(cal, rec, k, options);
  return cal;
}

}  // namespace hddcal
