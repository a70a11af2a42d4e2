// The maximum-likelihood calibration (method "ml"): see ml_calibrator.hpp and docs/model.md.
#include "hddcal/estimation/ml_calibrator.hpp"
#include "hddcal/core/sensor_model.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "estimation/rotations_model.hpp"
#include "estimation/solver.hpp"
#include "estimation/robust_fit.hpp"

namespace hddcal {
namespace {

/// Fitted step angles further than this from their nominal value are flagged (deg).
constexpr double kNominalMismatch_deg = 5.0;

MlParameters initial_parameters(const Recording& rec) {
  MlParameters p;
  const auto roll_idx = rec.steps_of(Rotation::Roll);
  p.roll = initial_step_angles(rec, Rotation::Roll);
  p.azimuth = initial_step_angles(rec, Rotation::Azimuth);
  const std::size_t acc = rec.accelerometer();
  std::vector<double> g;
  for (const auto& s : rec.steps) g.push_back(s.readings[acc].norm());
  std::nth_element(g.begin(), g.begin() + g.size() / 2, g.end());
  for (std::size_t k = 0; k < rec.triads.size(); ++k) {
    p.angles.push_back(Eigen::Vector3d::Zero());
    p.offsets.push_back(Eigen::Vector3d::Zero());
    if (k == acc) {
      p.fields.emplace_back(0.0, 0.0, g[g.size() / 2]);
    } else {
      // f_H = Tx(φ0) f_W at roll step 0, misalignment and offset neglected.
      p.fields.push_back(Tx(p.roll[0]).transpose() * rec.steps[roll_idx[0]].readings[k]);
    }
  }
  return p;
}

}  // namespace

Calibration calibrate_ml(const Recording& rec, const MlOptions& options) {
  if (uses_general_model(rec, options)) return calibrate_general(rec, options);
  check_coverage(rec, options.coverage);
  const std::size_t nt = rec.triads.size();
  std::vector<double> sigma = detail::initial_sigmas(rec, options);
  const bool estimate_noise = options.acc_sigma_mg <= 0 || options.mag_sigma_nT <= 0;

  MlParameters params = initial_parameters(rec);
  // Pass 0 in plain least squares when the noise is to be estimated: its σ is only a default,
  // so a threshold in σ units would mean little; the robust loss starts once σ is estimated.
  auto model = std::make_unique<detail::MlProblem>(rec, params, sigma, options.estimate_tilt,
                                                   estimate_noise ? 0.0 : options.huber_sigma);
  auto summary = model->solve(options.max_iterations);
  detail::check_summary(summary, "ml fit");
  int iterations = static_cast<int>(summary.iterations.size());

  const int passes = estimate_noise ? std::max(1, options.noise_passes) : 0;
  for (int pass = 0; pass < passes; ++pass) {
    detail::reestimate_sigmas(sigma, rec, options, model->step_residual_norms(), model->num_residuals(),
                              model->num_parameters());
    params = model->parameters();
    model = std::make_unique<detail::MlProblem>(rec, params, sigma, options.estimate_tilt, options.huber_sigma);
    summary = model->solve(options.max_iterations);
    detail::check_summary(summary, "ml fit");
    iterations += static_cast<int>(summary.iterations.size());
  }
  // Gross outliers (beyond kRejectSigma): one more solve with them all but rejected.
  const detail::Rejected rejected =
      options.huber_sigma > 0 ? detail::gross_outliers(model->step_residual_norms()) : detail::Rejected{};
  if (!rejected.empty()) {
    params = model->parameters();
    model = std::make_unique<detail::MlProblem>(rec, params, sigma, options.estimate_tilt, options.huber_sigma, rejected);
    summary = model->solve(options.max_iterations);
    detail::check_summary(summary, "ml fit");
    iterations += static_cast<int>(summary.iterations.size());
  }
  params = model->parameters();

  Calibration cal;
  cal.method = "ml";
  cal.iterations = iterations;
  cal.final_cost = summary.final_cost;
  cal.num_residuals = model->num_residuals();
  cal.num_parameters = model->num_parameters();
  const auto rms = model->rms_per_triad();
  for (std::size_t k = 0; k < nt; ++k) {
    TriadCalibration t;
    t.triad = rec.triads[k];
    t.angles_rad = params.angles[k];
    for (int a = 0; a < 3; ++a) t.angles_rad[a] = wrap_pi(t.angles_rad[a]);
    t.offset = params.offsets[k];
    t.field_W = params.fields[k];
    t.residual_rms = rms[k];
    t.noise_sigma = sigma[k];
    cal.triads.push_back(t);
  }
  for (double a : params.roll) cal.roll_angles_deg.push_back(rad2deg(a));
  for (double a : params.azimuth) cal.azimuth_angles_deg.push_back(rad2deg(a));
  if (options.estimate_tilt) {
    cal.tilt_deg = turntable_axis_deg(params.tilt);
  }

  if (options.compute_covariance) {
    std::vector<std::string> names;
    const Eigen::MatrixXd J = model->jacobian(&names);
    const Eigen::MatrixXd cov = detail::covariance_or_throw(J, names);
    const auto cols = model->angle_columns();
    // Column layout per triad: misalignment (3), offset (3), field (1 or 3).
    for (std::size_t k = 0; k < nt; ++k) {
      const int c = cols[k];
      cal.triads[k].covariance = cov.block(c, c, 6, 6);
    }
  }

  // Quality flags.
  std::vector<std::optional<double>> fitted(rec.steps.size());
  {
    const auto roll = rec.steps_of(Rotation::Roll), az = rec.steps_of(Rotation::Azimuth);
    for (std::size_t s = 0; s < roll.size(); ++s) fitted[roll[s]] = cal.roll_angles_deg[s];
    for (std::size_t s = 0; s < az.size(); ++s) fitted[az[s]] = cal.azimuth_angles_deg[s];
  }
  detail::add_step_fits(cal, rec, model->step_residual_norms(), fitted, options.huber_sigma, rejected);
  for (Rotation r : {Rotation::Roll, Rotation::Azimuth}) {
    const auto idx = rec.steps_of(r);
    const auto& fitted = r == Rotation::Roll ? cal.roll_angles_deg : cal.azimuth_angles_deg;
    for (std::size_t s = 0; s < idx.size(); ++s) {
      const auto& nominal = rec.steps[idx[s]].nominal_deg;
      if (!nominal) continue;
      const double d = rad2deg(wrap_pi(deg2rad(fitted[s] - *nominal)));
      if (std::abs(d) > kNominalMismatch_deg)
        cal.flags.push_back({"nominal_angle_mismatch",
                             fmt::format("{} step {}: fitted angle {:.1f}° is {:.1f}° from the "
                                         "nominal {:.1f}°",
                                         to_string(r), rec.steps[idx[s]].index, fitted[s], d, *nominal)});
    }
  }
  if (cal.tilt_deg && cal.tilt_deg->norm() > 0.5)
    cal.flags.push_back({"large_tilt", fmt::format("the turntable axis is tilted by {:.2f}°; level it",
                                                   cal.tilt_deg->norm())});
  if (summary.termination_type != ceres::CONVERGENCE)
    cal.flags.push_back({"not_converged", "the solver stopped before convergence: " + summary.message});
  return cal;
}

Eigen::MatrixXd cramer_rao_angles(const Recording& rec, const MlParameters& truth,
                                  const std::vector<double>& sigma, bool estimate_tilt) {
  detail::MlProblem model(rec, truth, sigma, estimate_tilt);
  std::vector<std::string> names;
  const Eigen::MatrixXd J = model.jacobian(&names);
  const Eigen::MatrixXd cov = detail::covariance_or_throw(J, names);
  const auto cols = model.angle_columns();
  const int n = static_cast<int>(cols.size()) * 3;
  Eigen::MatrixXd out(n, n);
  for (std::size_t a = 0; a < cols.size(); ++a)
    for (std::size_t b = 0; b < cols.size(); ++b)
      out.block<3, 3>(3 * a, 3 * b) = cov.block<3, 3>(cols[a], cols[b]);
  return out;
}

}  // namespace hddcal
