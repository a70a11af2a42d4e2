// The general model's estimator: the closed-form start (general_start.hpp), then maximum
// likelihood through the robust-fit driver, then the result with its observability report. The
// cross-validated search for its non-linear terms is term_search.cpp (general_fit.hpp between).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <optional>
#include <cmath>
#include <future>
#include <memory>

#include "estimation/general_fit.hpp"
#include "estimation/general_model.hpp"
#include "estimation/general_start.hpp"
#include "estimation/robust_fit.hpp"
#include "estimation/solver.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/pointing.hpp"
#include "estimation/estimators.hpp"

namespace hddcal {
namespace detail {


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

/// Where the search starts, and what it keeps when nothing is clearly better: every triad
/// linear, the loss the options ask for, no static offsets.
Candidate linear_candidate(const Recording& rec, const MlOptions& options) {
  const std::size_t nt = rec.triads.size();
  return {std::vector<NonlinearShape>(nt), options.huber_sigma > 0, std::vector<bool>(nt, false)};
}

/// The general model of `rec` as `candidate` has it (its terms, its loss, its static offsets),
/// fitted: from its own start, or from `warm` (the parameters of an earlier fit of these steps)
/// with that fit's noise `sigma` taken as known.
GeneralFit fit_general(const Recording& rec, const MlOptions& options, const Candidate& candidate,
                       const detail::GeneralParameters* warm, const std::vector<double>* sigma) {
  const bool scalar = scalar_on(rec, options);
  const auto groups = roll_groups(rec);
  const std::vector<int> group_of = group_of_steps(rec, groups, options.coverage);
  GeneralFit f;
  f.start = warm ? detail::GeneralStart{*warm, {}}
                 : detail::general_start(rec, group_of, groups.size(), scalar, options.gravity_mg);
  f.model = std::make_unique<detail::GeneralProblem>(rec, group_of, f.start.parameters, scalar, options.estimate_tilt,
                                                     candidate.shape, candidate.static_offset);
  MlOptions fit_options = options;
  if (!candidate.robust) fit_options.huber_sigma = 0.0;
  // A warm fold only ranks candidates by their held-out spread: the intermediate solves' ends
  // (robust_fit.hpp) place it within 1e-2 of ½χ² of its optimum.
  f.fit = detail::fit_robustly(*f.model, rec, fit_options, "ml fit (general model)", warm ? sigma : nullptr,
                               warm ? detail::SolveStage::Intermediate : detail::SolveStage::Final);
  return f;
}

}  // namespace detail

namespace {

using namespace detail;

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

/// Copies each non-linear triad's coefficients and, from the covariance columns, their σ.
void add_nonlinearities(Calibration& cal, const detail::GeneralProblem& model,
                        const std::vector<detail::Column>* columns, const Eigen::MatrixXd* cov) {
  const detail::GeneralParameters& p = model.parameters();
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    const NonlinearShape sh = model.nonlinear_shape(k);
    if (sh.linear()) continue;
    AxisNonlinearity nl;
    nl.shape = sh;
    nl.scale = p.nl_scale[k];
    nl.coefficients = p.nl[k];
    if (columns && cov)
      for (std::size_t c = 0; c < columns->size(); ++c) {
        const ParameterId& id = (*columns)[c].id;
        if (id.quantity == Quantity::Nonlinearity && id.owner == static_cast<int>(k))
          nl.sigma[static_cast<std::size_t>(id.component)] =
              std::sqrt(std::max((*cov)(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)), 0.0));
      }
    cal.triads[k].nonlinearity = nl;
  }
}

/// The calibration of a solved general model.

/// A triad whose axes lie beyond this from orthogonal (deg) is flagged: a sensor's own axes are
/// orthogonal to a fraction of a degree (the paper's Table 1: 0.2–0.6°), so a few degrees is a
/// mounting, a recording or a sign error rather than the sensor.
constexpr double kLargeNonOrthogonalityDeg = 3.0;

void flag_non_orthogonality(Calibration& cal) {
  for (const auto& t : cal.triads) {
    if (!t.scalar_K) continue;
    const Eigen::Vector3d n = t.non_orthogonality_deg();
    Eigen::Index worst = 0;
    if (n.cwiseAbs().maxCoeff(&worst) <= kLargeNonOrthogonalityDeg) continue;
    static constexpr const char* kPairs[] = {"xy", "xz", "yz"};
    cal.flags.push_back({FlagCode::LargeNonOrthogonality,
                         fmt::format("{}: its {} axes are {:.2f}° from orthogonal (beyond {:g}°): a sensor's own are "
                                     "within a fraction of a degree; check its mounting and the recording",
                                     t.triad.name, kPairs[worst], n[worst], kLargeNonOrthogonalityDeg)});
  }
}

/// Each triad whose static shots have an offset of their own: that offset, and the flag of how
/// far it lies from the turns' (the calibration's).
void flag_static_offsets(Calibration& cal, const detail::GeneralProblem& model) {
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    if (!model.static_offset(k)) continue;
    cal.triads[k].static_offset = Eigen::Vector3d(model.parameters().static_offsets[k].data());
    const Eigen::Vector3d d = *cal.triads[k].static_offset - cal.triads[k].offset;
    cal.flags.push_back({FlagCode::StaticOffsetApart,
                         fmt::format("{}: the static shots' offset lies [{:.0f}, {:.0f}, {:.0f}] {} ({:.0f} {}) from the turns': "
                                     "the held-out roll groups are predicted better with one of their own (a field that "
                                     "turns with the unit in one phase only: a magnetised fixture, or an offset that "
                                     "moved); the calibration's offset is the turns'",
                                     cal.triads[k].triad.name, d[0], d[1], d[2], cal.triads[k].triad.unit(), d.norm(),
                                     cal.triads[k].triad.unit())});
  }
}

}  // namespace

Calibration detail::general_result(detail::GeneralProblem& model, const detail::RobustFit& fit,
                                   const Recording& rec, const MlOptions& options) {
  const detail::GeneralParameters& p = model.parameters();
  const std::size_t ns = rec.steps.size();
  Calibration cal;
  cal.method = Method::Ml;
  cal.model = Model::General;
  cal.roll_reference = model.has_azimuth() ? RollReference::Housing : RollReference::Accelerometer;
  cal.solver = detail::solver_summary(fit, model.num_residuals(), model.num_parameters());
  const auto norms = model.step_residual_norms();
  for (std::size_t k = 0; k < rec.triads.size(); ++k) {
    double ss = 0;
    for (std::size_t i = 0; i < ns; ++i) ss += norms[i][k] * norms[i][k];
    const double rms = fit.sigma[k] * std::sqrt(ss / (3.0 * static_cast<double>(ns)));
    cal.triads.push_back(detail::triad_result(rec.triads[k], p.angles[k].data(), p.offsets[k].data(),
                                              p.fields[k].data(), rms, fit.sigma[k]));
    if (model.scalar()) cal.triads.back().scalar_K = scalar_matrix(p.K[k].data());
  }
  flag_non_orthogonality(cal);
  if (model.has_azimuth() && options.estimate_tilt) cal.tilt_deg = turntable_axis_deg({p.tilt[0], p.tilt[1]});

  if (options.compute_covariance) {
    const detail::GlobalCovariance cov = detail::global_covariance(model);
    detail::assign_triad_covariances(cal, cov.covariance, cov.columns, model.scalar());
    add_observability(cal, rec, model, cov.columns, &cov.covariance, options);
    add_nonlinearities(cal, model, &cov.columns, &cov.covariance);
  } else {
    add_observability(cal, rec, model, {}, nullptr, options);
    add_nonlinearities(cal, model, nullptr, nullptr);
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

namespace {

/// A roll group's pointing moved beyond this many of its σ by the terms chosen is a move the
/// held-out spread cannot see: it scores the shots' scatter within each group, not where the
/// group as a whole points.
constexpr double kGroupMoveSigma = 3.0;

/// How far each roll group's pointing moved from the linear fit `lin` to the chosen `ch` (rad)
/// and that move's σ (the chosen fit's pointing σ from `cal`'s observability).
struct GroupMove {
  std::string group;
  double move_rad = 0.0, sigma_rad = 0.0;
};
std::vector<GroupMove> group_moves(const Recording& rec, const detail::GeneralParameters& lin,
                                   const detail::GeneralParameters& ch, const Calibration& cal) {
  std::vector<GroupMove> out;
  const auto groups = roll_groups(rec);
  for (std::size_t g = 0; g < groups.size() && g < lin.pointing.size() && g < ch.pointing.size(); ++g) {
    double s_theta = 0, s_psi = 0;
    for (const auto& o : cal.observability)
      if (o.parameter.quantity == Quantity::Pointing && o.parameter.owner == static_cast<int>(g))
        (o.parameter.component == 0 ? s_theta : s_psi) = o.sigma;
    const double c = std::cos(ch.pointing[g][0]);
    GroupMove m;
    m.group = groups[g];
    m.move_rad = std::hypot(wrap_pi(ch.pointing[g][0] - lin.pointing[g][0]), c * wrap_pi(ch.pointing[g][1] - lin.pointing[g][1]));
    m.sigma_rad = std::hypot(s_theta, c * s_psi);
    out.push_back(m);
  }
  return out;
}

/// Σ over steps and triads of the whitened squared residuals of `model`, in the noise `unit`
/// (per triad): two fits compared on one scale.
double chi2_in(detail::GeneralProblem& model, const std::vector<double>& sigma, const std::vector<double>& unit) {
  double sum = 0.0;
  for (const auto& step : model.step_residual_norms())
    for (std::size_t k = 0; k < step.size(); ++k) sum += std::pow(step[k] * sigma[k] / unit[k], 2);
  return sum;
}

/// Whether the whole recording supports the chosen terms over the linear fit: the drop of χ²
/// (both in the chosen fit's noise) beyond χ²'s 99.9 % quantile for the parameters added
/// (Wilson–Hilferty).
bool whole_recording_supports(GeneralFit& linear, GeneralFit& chosen) {
  const double added = static_cast<double>(chosen.model->num_parameters()) -
                       static_cast<double>(linear.model->num_parameters());
  if (added <= 0) return true;
  const double drop = chi2_in(*linear.model, linear.fit.sigma, chosen.fit.sigma) -
                      chi2_in(*chosen.model, chosen.fit.sigma, chosen.fit.sigma);
  const double h = 2.0 / (9.0 * added);
  const double quantile = added * std::pow(1.0 - h + 3.0902 * std::sqrt(h), 3);
  return drop > quantile;
}

}  // namespace

bool uses_general_model(const Recording& rec, const MlOptions& o) {
  return scalar_on(rec, o) || has_static_shots(rec) || roll_groups(rec).size() > 1;
}

namespace {

/// The terms chosen against the linear fit: a roll group's pointing moved beyond kGroupMoveSigma
/// is flagged with its size; where the whole recording does not support the terms either
/// (whole_recording_supports), the linear calibration is the result, flagged.
void check_group_moves(const Recording& rec, const MlOptions& options, GeneralFit& linear, GeneralFit& chosen,
                       Calibration& cal) {
  std::vector<std::string> moved;
  for (const auto& m : group_moves(rec, linear.model->parameters(), chosen.model->parameters(), cal))
    if (m.sigma_rad > 0 && m.move_rad > kGroupMoveSigma * m.sigma_rad)
      moved.push_back(fmt::format("{} {:.3f}° ({:.0f}σ)", m.group, rad2deg(m.move_rad), m.move_rad / m.sigma_rad));
  if (moved.empty()) return;
  if (whole_recording_supports(linear, chosen)) {
    cal.flags.push_back({FlagCode::GroupDirectionMoved,
                         fmt::format("the terms chosen move roll group {} from the linear fit's pointing: a bias common "
                                     "to a group, which the held-out spread cannot see; the whole recording supports "
                                     "the terms",
                                     fmt::join(moved, ", "))});
    return;
  }
  const Candidate lin = linear_candidate(rec, options);
  GeneralFit refit = fit_general(rec, options, lin);
  MlOptions o = options;
  if (!lin.robust) o.huber_sigma = 0.0;
  std::vector<QualityFlag> kept;
  for (auto& f : cal.flags)
    if (f.code == FlagCode::ScalarStartSphere || f.code == FlagCode::RollRelativeToAccelerometer) kept.push_back(f);
  cal = general_result(*refit.model, refit.fit, rec, o);
  cal.flags.insert(cal.flags.begin(), kept.begin(), kept.end());
  cal.flags.push_back({FlagCode::TermsNotSupported,
                       fmt::format("the terms the held-out spread chose moved roll group {} and the whole recording "
                                   "does not support them: the linear calibration is kept",
                                   fmt::join(moved, ", "))});
  detail::flag_convergence(cal, refit.fit.summary);
}

}  // namespace

Calibration calibrate_general(const Recording& rec, const MlOptions& options) {
  options.validate();
  check_readings(rec, options.coverage.limits);
  std::optional<GeneralFit> whole;
  const Candidate candidate = choose_candidate(rec, options, whole);
  MlOptions final_options = options;
  if (!candidate.robust) final_options.huber_sigma = 0.0;
  // The search's own first fit is the result when it changed nothing.
  const bool unchanged = candidate == linear_candidate(rec, options);
  GeneralFit chosen = whole && unchanged ? std::move(*whole) : fit_general(rec, options, candidate);
  const detail::GeneralStart& start = chosen.start;
  Calibration cal = general_result(*chosen.model, chosen.fit, rec, final_options);
  const detail::RobustFit& fit = chosen.fit;
  // These two flags come first: they say how to read the rest.
  std::vector<QualityFlag> flags;
  if (!start.sphere_starts.empty())
    flags.emplace_back(FlagCode::ScalarStartSphere,
                       fmt::format("the shots of {} do not span an ellipsoid; the scalar fit started from a sphere",
                                   fmt::join(start.sphere_starts, ", ")));
  if (cal.roll_reference == RollReference::Accelerometer)
    flags.emplace_back(FlagCode::RollRelativeToAccelerometer,
                       "no azimuth turn: the roll misalignments are relative to the accelerometer (its roll is 0 by "
                       "definition)");
  for (auto& f : cal.flags) flags.push_back(std::move(f));
  cal.flags = std::move(flags);
  if (candidate.robust != (options.huber_sigma > 0))
    cal.flags.push_back({FlagCode::RobustLossOff,
                         fmt::format("the robust loss (Huber at {:g}σ) was set aside: least squares predicts the held-out "
                                     "roll groups better, so the largest residuals are systematic, not outliers",
                                     options.huber_sigma)});
  flag_static_offsets(cal, *chosen.model);
  detail::flag_convergence(cal, fit.summary);
  if (!unchanged && whole && options.compute_covariance) check_group_moves(rec, options, *whole, chosen, cal);
  return cal;
}

}  // namespace hddcal
