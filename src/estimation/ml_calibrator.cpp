// The maximum-likelihood calibration (method "ml") with the rotations model: see
// ml_calibrator.hpp and docs/model.md. The general model is in general_calibrator.cpp.
#include "hddcal/estimation/ml_calibrator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/enum_names.hpp"
#include "estimation/estimators.hpp"
#include "estimation/robust_fit.hpp"
#include "estimation/rotations_model.hpp"
#include "estimation/solver.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "hddcal/io/plausibility.hpp"

namespace hddcal {
namespace {

/// Fitted step angles further than this from their nominal value are flagged (deg).
constexpr double kNominalMismatch_deg = 5.0;
/// A turntable axis tilted by more than this is flagged (deg).
constexpr double kLargeTilt_deg = 0.5;

/// Flags the steps whose fitted angle is far from the recorded nominal one.
void flag_nominal_mismatch(Calibration& cal, const Recording& rec) {
  for (const StepFit& f : cal.step_fits) {
    const Step& s = rec.steps[f.step];
    if (!s.nominal_deg || !f.angle_deg) continue;
    const double d = rad2deg(wrap_pi(deg2rad(*f.angle_deg - *s.nominal_deg)));
    if (std::abs(d) > kNominalMismatch_deg)
      cal.flags.push_back({FlagCode::NominalAngleMismatch,
                           fmt::format("{} step {}: fitted angle {:.1f}° is {:.1f}° from the nominal {:.1f}°",
                                       to_string(s.rotation), s.index, *f.angle_deg, d, *s.nominal_deg)});
  }
}

/// The calibration of a solved rotations model.
Calibration rotations_result(detail::RotationsProblem& model, const detail::RobustFit& fit, const Recording& rec,
                             const MlOptions& options) {
  const MlParameters params = model.parameters();
  Calibration cal;
  cal.method = Method::Ml;
  cal.model = Model::Rotations;
  cal.solver = detail::solver_summary(fit, model.num_residuals(), model.num_parameters());
  const auto rms = model.rms_per_triad();
  for (std::size_t k = 0; k < rec.triads.size(); ++k)
    cal.triads.push_back(detail::triad_result(rec.triads[k], params.angles[k].data(), params.offsets[k].data(),
                                              params.fields[k].data(), rms[k], fit.sigma[k]));
  if (options.estimate_tilt) cal.tilt_deg = turntable_axis_deg(params.tilt);
  if (options.compute_covariance) {
    const detail::GlobalCovariance cov = detail::global_covariance(model);
    detail::assign_triad_covariances(cal, cov.covariance, cov.columns, false);
  }
  // Per step: the fitted angle (deg, unwrapped along the turn), the weight, the outliers.
  std::vector<std::optional<double>> fitted(rec.steps.size());
  const auto roll = rec.steps_of(StepKind::Roll), az = rec.steps_of(StepKind::Azimuth);
  for (std::size_t s = 0; s < roll.size(); ++s) fitted[roll[s]] = rad2deg(params.roll[s]);
  for (std::size_t s = 0; s < az.size(); ++s) fitted[az[s]] = rad2deg(params.azimuth[s]);
  detail::add_step_fits(cal, rec, model.step_residual_norms(), fitted, options.huber_sigma, fit.rejected);
  flag_nominal_mismatch(cal, rec);
  if (cal.tilt_deg && cal.tilt_deg->norm() > kLargeTilt_deg)
    cal.flags.push_back({FlagCode::LargeTilt, fmt::format("the turntable axis is tilted by {:.2f}°; level it",
                                                   cal.tilt_deg->norm())});
  detail::flag_convergence(cal, fit.summary);
  return cal;
}

constexpr detail::EnumNames<ScalarMode, 3> kScalarModes{
    {{ScalarMode::On, "on"}, {ScalarMode::Off, "off"}, {ScalarMode::Auto, "auto"}}};

}  // namespace

const char* to_string(ScalarMode m) { return detail::enum_name(kScalarModes, m); }
std::optional<ScalarMode> scalar_mode_from_string(std::string_view t) { return detail::enum_from_name(kScalarModes, t); }

void MlOptions::validate() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw ArgumentError(what);
  };
  require(std::isfinite(acc_sigma_mg) && acc_sigma_mg >= 0, "the accelerometer noise σ must be ≥ 0 mg (0: estimate it)");
  require(std::isfinite(mag_sigma_nT) && mag_sigma_nT >= 0, "the magnetometer noise σ must be ≥ 0 nT (0: estimate it)");
  require(max_iterations >= 1, "at least one solver iteration is needed");
  require(noise_passes >= 0, "the noise passes must be ≥ 0");
  require(std::isfinite(huber_sigma) && huber_sigma >= 0, "the Huber threshold must be ≥ 0 σ (0: least squares)");
  check_reference_gravity(gravity_mg, "the gravity that sets the accelerometer's scale,");
  coverage.validate();
  for (const auto& [name, sh] : nonlinear_shape) {
    require(sh.degree >= 1 && sh.degree <= kMaxNonlinearDegree,
            fmt::format("the non-linear degree of {} must lie in 1 … {}", name, kMaxNonlinearDegree));
    require(sh.cross >= 0 && sh.cross <= 2, fmt::format("the cross-coupling of {} must be 0 (none), 1 or 2", name));
  }
}

Calibration calibrate_ml(const Recording& rec, const MlOptions& options) {
  options.validate();
  if (uses_general_model(rec, options)) return calibrate_general(rec, options);
  check_coverage(rec, options.coverage);
  detail::RotationsProblem model(rec, detail::initial_parameters(rec), options.estimate_tilt);
  const detail::RobustFit fit = detail::fit_robustly(model, rec, options, "ml fit");
  return rotations_result(model, fit, rec, options);
}

Eigen::MatrixXd cramer_rao_angles(const Recording& rec, const MlParameters& truth,
                                  const std::vector<double>& sigma, bool estimate_tilt) {
  detail::RotationsProblem model(rec, truth, estimate_tilt);
  model.build(sigma, {});
  const detail::GlobalCovariance global = detail::global_covariance(model);
  const Eigen::MatrixXd& cov = global.covariance;
  const std::vector<detail::Column>& columns = global.columns;
  // The angle block [γ, δ, ε] of each triad.
  std::vector<Eigen::Index> cols;
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c].id.quantity == Quantity::Misalignment) cols.push_back(static_cast<Eigen::Index>(c));
  const auto n = static_cast<Eigen::Index>(cols.size());
  Eigen::MatrixXd out(n, n);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) out(a, b) = cov(cols[static_cast<std::size_t>(a)], cols[static_cast<std::size_t>(b)]);
  return out;
}

}  // namespace hddcal
