// The general model's estimator: the closed-form start (general_start.hpp), then maximum
// likelihood through the robust-fit driver, then the result with its observability report.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "estimation/general_model.hpp"
#include "estimation/general_start.hpp"
#include "estimation/robust_fit.hpp"
#include "estimation/solver.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"

namespace hddcal {
namespace {

bool scalar_on(const Recording& rec, const MlOptions& o) {
  return o.scalar == ScalarMode::On || (o.scalar == ScalarMode::Auto && has_static_shots(rec));
}

/// Per step its roll group's index (roll steps) or −1; every group must hold enough steps
/// to show its axis (ObservabilityError).
std::vector<int> group_of_steps(const Recording& rec, const std::vector<std::string>& groups,
                                const CoverageOptions& coverage) {
  if (groups.empty())
    throw ObservabilityError("the recording has no roll rotation: the misalignments need at least one roll group "
                             "(shots rolled about the housing axis at one pointing)");
  std::vector<int> group_of(rec.steps.size(), -1);
  for (std::size_t i = 0; i < rec.steps.size(); ++i)
    if (rec.steps[i].rotation == StepKind::Roll)
      group_of[i] = static_cast<int>(std::find(groups.begin(), groups.end(), rec.steps[i].group) - groups.begin());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto n = std::count(group_of.begin(), group_of.end(), static_cast<int>(g));
    if (n < coverage.min_group_steps)
      throw ObservabilityError(fmt::format("roll group '{}' has only {} steps; at least {} are needed", groups[g], n,
                                           coverage.min_group_steps));
  }
  return group_of;
}

/// The observability report: every determined parameter with its σ (per-shot ones left
/// out), then every gauge with its reason.
void add_observability(Calibration& cal, const Recording& rec, const detail::GeneralProblem& model,
                       const std::vector<detail::Column>& columns, const Eigen::MatrixXd* cov, const MlOptions& options) {
  if (cov)
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (is_per_shot(columns[c].id.quantity)) continue;
      const auto i = static_cast<Eigen::Index>(c);
      cal.observability.push_back(
          {columns[c].id, columns[c].label, ParameterStatus::Determined, std::sqrt(std::max((*cov)(i, i), 0.0)), ""});
    }
  auto fixed = [&](const ParameterId& id, const std::string& note) {
    cal.observability.push_back({id, detail::parameter_label(id, rec), ParameterStatus::Fixed, 0.0, note});
  };
  const int acc = static_cast<int>(rec.accelerometer());
  fixed({Quantity::Field, static_cast<int>(rec.magnetometers().front()), 0},
        "W's azimuth: the first magnetometer's field has no x component");
  if (!model.has_azimuth())
    fixed({Quantity::Misalignment, acc, 2},
          "no position of known roll (an azimuth turn gives one): every roll misalignment is relative to the "
          "accelerometer's");
  if (model.scalar()) {
    fixed({Quantity::Field, acc, 2}, fmt::format("gravity held at {} mg: it sets the accelerometer's scale", options.gravity_mg));
    for (auto k : rec.magnetometers())
      fixed({Quantity::Scalar, static_cast<int>(k), 0},
            "a magnetometer's absolute scale needs a known field: sensitivities are relative to its x axis");
  }
}

/// The calibration of a solved general model.
Calibration general_result(detail::GeneralProblem& model, const detail::RobustFit& fit, const Recording& rec,
                           const MlOptions& options) {
  const detail::GeneralParameters& p = model.parameters();
  const std::size_t ns = rec.steps.size();
  Calibration cal;
  cal.method = Method::Ml;
  cal.model = Model::General;
  cal.roll_reference = model.has_azimuth() ? RollReference::Housing : RollReference::Accelerometer;
  cal.iterations = fit.iterations;
  cal.final_cost = fit.summary.final_cost;
  cal.num_residuals = model.num_residuals();
  const auto norms = model.step_residual_norms();
  for (std::size_t k = 0; k < rec.triads.size(); ++k) {
    double ss = 0;
    for (std::size_t i = 0; i < ns; ++i) ss += norms[i][k] * norms[i][k];
    const double rms = fit.sigma[k] * std::sqrt(ss / (3.0 * static_cast<double>(ns)));
    cal.triads.push_back(detail::triad_result(rec.triads[k], p.angles[k].data(), p.offsets[k].data(),
                                              p.fields[k].data(), rms, fit.sigma[k]));
    if (model.scalar()) cal.triads.back().scalar_K = scalar_matrix(p.K[k].data());
  }
  if (model.has_azimuth() && options.estimate_tilt) cal.tilt_deg = turntable_axis_deg({p.tilt[0], p.tilt[1]});

  cal.num_parameters = model.num_parameters();
  if (options.compute_covariance) {
    const detail::GlobalCovariance cov = detail::global_covariance(model);
    detail::assign_triad_covariances(cal, cov.covariance, cov.columns, model.scalar());
    add_observability(cal, rec, model, cov.columns, &cov.covariance, options);
  } else {
    add_observability(cal, rec, model, {}, nullptr, options);
  }

  // Per step: the fitted angle, the robust weight and the outliers, named.
  std::vector<std::optional<double>> fitted(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    if (rec.steps[i].rotation == StepKind::Roll) fitted[i] = rad2deg(wrap_pi(p.phi[i]));
    if (rec.steps[i].rotation == StepKind::Azimuth) fitted[i] = rad2deg(wrap_pi(p.psi[i]));
  }
  detail::add_step_fits(cal, rec, norms, fitted, options.huber_sigma, fit.rejected);
  return cal;
}

}  // namespace

bool uses_general_model(const Recording& rec, const MlOptions& o) {
  return scalar_on(rec, o) || has_static_shots(rec) || roll_groups(rec).size() > 1;
}

Calibration calibrate_general(const Recording& rec, const MlOptions& options) {
  options.validate();
  check_readings(rec);
  const bool scalar = scalar_on(rec, options);
  const auto groups = roll_groups(rec);
  const std::vector<int> group_of = group_of_steps(rec, groups, options.coverage);
  detail::GeneralStart start = detail::general_start(rec, group_of, groups.size(), scalar, options.gravity_mg);
  detail::GeneralProblem model(rec, group_of, start.parameters, scalar, options.estimate_tilt);
  const detail::RobustFit fit = detail::fit_robustly(model, rec, options, "ml fit (general model)");
  Calibration cal = general_result(model, fit, rec, options);
  if (!start.sphere_starts.empty())
    cal.flags.insert(cal.flags.begin(),
                     {"scalar_start_sphere", fmt::format("the shots of {} do not span an ellipsoid; the scalar fit "
                                                         "started from a sphere",
                                                         fmt::join(start.sphere_starts, ", "))});
  if (cal.roll_reference == RollReference::Accelerometer)
    cal.flags.insert(cal.flags.begin() + static_cast<std::ptrdiff_t>(!start.sphere_starts.empty()),
                     {"roll_relative_to_accelerometer",
                      "no azimuth turn: the roll misalignments are relative to the accelerometer (its roll is 0 by "
                      "definition)"});
  detail::flag_convergence(cal, fit.summary);
  return cal;
}

}  // namespace hddcal
