// The general model's estimator: closed-form start (ellipsoid or sphere fit per triad, then
// each shot's orientation from gravity and field by the TRIAD construction), then maximum
// likelihood with a robust loss, noise re-estimated without the outliers.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>

#include "estimation/general_model.hpp"
#include "hddcal/estimation/ellipsoid_fit.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"
#include "estimation/solver.hpp"
#include "estimation/robust_fit.hpp"

namespace hddcal {
namespace {

/// Fewest steps of a roll group (it must determine the roll axis in every triad).
constexpr int kMinGroupSteps = 4;

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// Rotation R (f_H = R f_W) that takes the W pair (a_W, b_W) to the H pair (a_H, b_H), the
/// first vector exactly, the second in its plane (the TRIAD construction).
Eigen::Matrix3d triad_rotation(const Eigen::Vector3d& a_H, const Eigen::Vector3d& b_H, const Eigen::Vector3d& a_W,
                               const Eigen::Vector3d& b_W) {
  auto frame = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    Eigen::Matrix3d F;
    F.col(0) = a.normalized();
    F.col(1) = a.cross(b).normalized();
    F.col(2) = F.col(0).cross(F.col(1));
    return F;
  };
  return frame(a_H, b_H) * frame(a_W, b_W).transpose();
}

bool has_static(const Recording& rec) {
  return std::any_of(rec.steps.begin(), rec.steps.end(), [](const Step& s) { return s.rotation == Rotation::Static; });
}

std::vector<std::string> roll_groups(const Recording& rec) {
  std::vector<std::string> g;
  for (auto i : rec.steps_of(Rotation::Roll))
    if (std::find(g.begin(), g.end(), rec.steps[i].group) == g.end()) g.push_back(rec.steps[i].group);
  return g;
}

bool scalar_on(const Recording& rec, const MlOptions& o) {
  return o.scalar == ScalarMode::On || (o.scalar == ScalarMode::Auto && has_static(rec));
}

std::array<double, 3> arr(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

}  // namespace

bool uses_general_model(const Recording& rec, const MlOptions& o) {
  return scalar_on(rec, o) || has_static(rec) || roll_groups(rec).size() > 1;
}

Calibration calibrate_general(const Recording& rec, const MlOptions& options) {
  check_readings(rec);
  const std::size_t nt = rec.triads.size(), ns = rec.steps.size();
  const std::size_t acc = rec.accelerometer();
  const auto mags = rec.magnetometers();
  const bool scalar = scalar_on(rec, options);

  // Roll groups: each must hold enough steps to show its axis.
  const auto groups = roll_groups(rec);
  if (groups.empty())
    throw ObservabilityError("the recording has no roll rotation: the misalignments need at least one roll group "
                             "(shots rolled about the housing axis at one pointing)");
  std::vector<int> group_of(ns, -1);
  for (std::size_t i = 0; i < ns; ++i)
    if (rec.steps[i].rotation == Rotation::Roll)
      group_of[i] = static_cast<int>(std::find(groups.begin(), groups.end(), rec.steps[i].group) - groups.begin());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto n = std::count(group_of.begin(), group_of.end(), static_cast<int>(g));
    if (n < kMinGroupSteps)
      throw ObservabilityError(fmt::format("roll group '{}' has only {} steps; at least {} are needed", groups[g], n,
                                           kMinGroupSteps));
  }

  // Closed-form start per triad: the scalar fit (ellipsoid, or a sphere where the shots do
  // not span one), the corrected vectors u = K⁻¹ (m − o).
  detail::GeneralParameters p;
  std::vector<std::vector<Eigen::Vector3d>> u(nt);
  std::vector<std::string> start_notes;
  for (std::size_t k = 0; k < nt; ++k) {
    std::vector<Eigen::Vector3d> m;
    for (const auto& s : rec.steps) m.push_back(s.readings[k]);
    const double radius = k == acc && scalar ? options.gravity_mg : 0.0;
    EllipsoidFit f;
    if (scalar) {
      try {
        f = fit_ellipsoid(m, radius);
      } catch (const ObservabilityError&) {
        f = fit_sphere(m, radius);
        start_notes.push_back(rec.triads[k].name);
      }
    } else {
      f = fit_sphere(m, 0.0);
    }
    p.K.push_back({f.K(0, 0), f.K(1, 0), f.K(1, 1), f.K(2, 0), f.K(2, 1), f.K(2, 2)});
    p.angles.push_back({0.0, 0.0, 0.0});
    p.offsets.push_back(arr(f.offset));
    const Eigen::Matrix3d Kinv = f.K.inverse();
    for (const auto& v : m) u[k].push_back(Kinv * (v - f.offset));
  }
  // Fields in W: gravity down; the first magnetometer's in the y–z plane at the mean dip.
  std::vector<double> g_norm, angle;
  for (std::size_t i = 0; i < ns; ++i) {
    g_norm.push_back(u[acc][i].norm());
    angle.push_back(std::acos(std::clamp(u[acc][i].normalized().dot(u[mags.front()][i].normalized()), -1.0, 1.0)));
  }
  const double g = scalar ? options.gravity_mg : median(g_norm);
  const double a = median(angle);  // angle between down and the field: 90° − dip
  for (std::size_t k = 0; k < nt; ++k) {
    if (k == acc) {
      p.fields.push_back({0.0, 0.0, g});
      continue;
    }
    std::vector<double> b;
    for (const auto& v : u[k]) b.push_back(v.norm());
    const double B = median(b);
    p.fields.push_back({0.0, B * std::sin(a), B * std::cos(a)});
  }
  const Eigen::Vector3d g_W(0, 0, g), b_W(p.fields[mags.front()][0], p.fields[mags.front()][1], p.fields[mags.front()][2]);

  // Each shot's orientation, then what the procedure shares.
  std::vector<Eigen::Matrix3d> R(ns);
  for (std::size_t i = 0; i < ns; ++i) R[i] = triad_rotation(u[acc][i], u[mags.front()][i], g_W, b_W);
  p.phi.assign(ns, 0.0);
  p.psi.assign(ns, 0.0);
  p.q.assign(ns, {0.0, 0.0, 0.0, 1.0});
  p.pointing.assign(groups.size(), {0.0, 0.0});
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    // The pointing is the first row of R (Tx leaves it): [cθ cψ, cθ sψ, −sθ].
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < ns; ++i)
      if (group_of[i] == static_cast<int>(gi)) x += R[i].row(0).transpose();
    x.normalize();
    const double theta = std::asin(std::clamp(-x[2], -1.0, 1.0)), psi = std::atan2(x[1], x[0]);
    p.pointing[gi] = {theta, psi};
    const Eigen::Matrix3d P = Ty(theta) * Tz(psi);
    for (std::size_t i = 0; i < ns; ++i)
      if (group_of[i] == static_cast<int>(gi)) {
        const Eigen::Matrix3d T = R[i] * P.transpose();
        p.phi[i] = std::atan2(T(1, 2), T(1, 1));
      }
  }
  const auto az = rec.steps_of(Rotation::Azimuth);
  if (!az.empty()) {
    const Eigen::Vector3d x = R[az.front()].row(0).transpose().normalized();
    p.start = {std::asin(std::clamp(-x[2], -1.0, 1.0)), std::atan2(x[1], x[0])};
    const Eigen::Matrix3d A = Ty(p.start[0]) * Tz(p.start[1]);
    for (auto i : az) {
      const Eigen::Matrix3d T = R[i] * A.transpose();
      p.psi[i] = i == az.front() ? 0.0 : std::atan2(T(0, 1), T(0, 0));
    }
  }
  for (std::size_t i = 0; i < ns; ++i)
    if (rec.steps[i].rotation == Rotation::Static) {
      const Eigen::Quaterniond q(R[i]);
      p.q[i] = {q.x(), q.y(), q.z(), q.w()};
    }

  // Maximum likelihood, then the noise re-estimated (outliers left out) and solved again.
  std::vector<double> sigma = detail::initial_sigmas(rec, options);
  detail::GeneralConfig config;
  config.scalar = scalar;
  config.estimate_tilt = options.estimate_tilt;
  config.huber_sigma = options.huber_sigma;
  config.gravity_mg = options.gravity_mg;
  // Pass 0 in plain least squares when the noise is to be estimated (its σ is only a default);
  // the robust loss starts once σ is estimated.
  const bool estimate_noise = options.acc_sigma_mg <= 0 || options.mag_sigma_nT <= 0;
  if (estimate_noise) config.huber_sigma = 0.0;
  auto model = std::make_unique<detail::GeneralProblem>(rec, group_of, p, sigma, config);
  auto summary = model->solve(options.max_iterations);
  detail::check_summary(summary, "ml fit (general model)");
  int iterations = static_cast<int>(summary.iterations.size());
  config.huber_sigma = options.huber_sigma;
  const int passes = estimate_noise ? std::max(1, options.noise_passes) : 0;
  for (int pass = 0; pass < passes; ++pass) {
    detail::reestimate_sigmas(sigma, rec, options, model->step_residual_norms(), model->num_residuals(),
                              model->num_parameters());
    model = std::make_unique<detail::GeneralProblem>(rec, group_of, model->parameters(), sigma, config);
    summary = model->solve(options.max_iterations);
    detail::check_summary(summary, "ml fit (general model)");
    iterations += static_cast<int>(summary.iterations.size());
  }
  // Gross outliers (beyond kRejectSigma): one more solve with them all but rejected.
  if (options.huber_sigma > 0) config.rejected = detail::gross_outliers(model->step_residual_norms());
  if (!config.rejected.empty()) {
    model = std::make_unique<detail::GeneralProblem>(rec, group_of, model->parameters(), sigma, config);
    summary = model->solve(options.max_iterations);
    detail::check_summary(summary, "ml fit (general model)");
    iterations += static_cast<int>(summary.iterations.size());
  }
  const detail::GeneralParameters& fit = model->parameters();

  Calibration cal;
  cal.method = "ml";
  cal.model = "general";
  cal.roll_reference = model->has_azimuth() ? "housing" : "accelerometer";
  cal.iterations = iterations;
  cal.final_cost = summary.final_cost;
  cal.num_residuals = model->num_residuals();
  const auto norms = model->step_residual_norms();
  for (std::size_t k = 0; k < nt; ++k) {
    TriadCalibration t;
    t.triad = rec.triads[k];
    for (int i = 0; i < 3; ++i) t.angles_rad[i] = wrap_pi(fit.angles[k][static_cast<std::size_t>(i)]);
    t.offset = Eigen::Vector3d(fit.offsets[k][0], fit.offsets[k][1], fit.offsets[k][2]);
    t.field_W = Eigen::Vector3d(fit.fields[k][0], fit.fields[k][1], fit.fields[k][2]);
    if (scalar) t.scalar_K = scalar_matrix(fit.K[k].data());
    double ss = 0;
    for (std::size_t i = 0; i < ns; ++i) ss += norms[i][k] * norms[i][k];
    t.residual_rms = sigma[k] * std::sqrt(ss / (3.0 * static_cast<double>(ns)));
    t.noise_sigma = sigma[k];
    cal.triads.push_back(t);
  }
  if (model->has_azimuth() && options.estimate_tilt) cal.tilt_deg = turntable_axis_deg({fit.tilt[0], fit.tilt[1]});

  // Covariance and the observability report: every free parameter with its σ, every gauge.
  std::vector<std::string> names;
  const Eigen::MatrixXd J = model->jacobian(&names);
  cal.num_parameters = static_cast<std::size_t>(J.cols());
  if (options.compute_covariance) {
    const Eigen::MatrixXd cov = detail::covariance_or_throw(J, names);
    std::map<std::string, Eigen::Index> col;
    for (Eigen::Index c = 0; c < static_cast<Eigen::Index>(names.size()); ++c) col[names[static_cast<std::size_t>(c)]] = c;
    for (std::size_t k = 0; k < nt; ++k) {
      const std::string& n = rec.triads[k].name;
      std::array<std::string, 6> keys{n + " misalignment (azimuth)", n + " misalignment (pitch)", n + " misalignment (roll)",
                                      n + " offset (x)", n + " offset (y)", n + " offset (z)"};
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
          const auto a = col.find(keys[static_cast<std::size_t>(r)]), b = col.find(keys[static_cast<std::size_t>(c)]);
          if (a != col.end() && b != col.end()) cal.triads[k].covariance(r, c) = cov(a->second, b->second);
        }
      if (scalar) {
        Eigen::Matrix<double, 6, 1> s = Eigen::Matrix<double, 6, 1>::Zero();
        for (int i = 0; i < 6; ++i)
          if (const auto a = col.find(fmt::format("{} scalar (k{})", n, i)); a != col.end()) s[i] = std::sqrt(cov(a->second, a->second));
        cal.triads[k].scalar_sigma = s;
      }
    }
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (names[c].find(" step ") != std::string::npos) continue;  // per-shot nuisance parameters
      cal.observability.push_back({names[c], "determined", std::sqrt(std::max(cov(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)), 0.0)), ""});
    }
  }
  const std::string& m1 = rec.triads[mags.front()].name;
  cal.observability.push_back({m1 + " field (x)", "fixed", 0.0, "W's azimuth: the first magnetometer's field has no x component"});
  if (!model->has_azimuth())
    cal.observability.push_back({"acc misalignment (roll)", "fixed", 0.0,
                                 "no position of known roll (an azimuth turn gives one): every roll misalignment is "
                                 "relative to the accelerometer's"});
  if (scalar) {
    cal.observability.push_back({"acc field (z)", "fixed", 0.0, fmt::format("gravity held at {} mg: it sets the accelerometer's scale", options.gravity_mg)});
    for (auto k : mags)
      cal.observability.push_back({rec.triads[k].name + " scalar (k0)", "fixed", 0.0,
                                   "a magnetometer's absolute scale needs a known field: sensitivities are relative to its x axis"});
  }
  if (!start_notes.empty())
    cal.flags.push_back({"scalar_start_sphere", fmt::format("the shots of {} do not span an ellipsoid; the scalar fit started from a sphere",
                                                            fmt::join(start_notes, ", "))});
  if (cal.roll_reference == "accelerometer")
    cal.flags.push_back({"roll_relative_to_accelerometer",
                         "no azimuth turn: the roll misalignments are relative to the accelerometer (its roll is 0 by definition)"});

  // Per step: the fitted angle, the robust weight and the outliers, named.
  std::vector<std::optional<double>> fitted(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    if (rec.steps[i].rotation == Rotation::Roll) fitted[i] = rad2deg(wrap_pi(fit.phi[i]));
    if (rec.steps[i].rotation == Rotation::Azimuth) fitted[i] = rad2deg(wrap_pi(fit.psi[i]));
  }
  detail::add_step_fits(cal, rec, norms, fitted, options.huber_sigma, config.rejected);
  if (summary.termination_type != ceres::CONVERGENCE)
    cal.flags.push_back({"not_converged", "the solver stopped before convergence: " + summary.message});
  return cal;
}

}  // namespace hddcal
