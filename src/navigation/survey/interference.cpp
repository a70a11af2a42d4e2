#include "hddcal/navigation/survey/interference.hpp"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "navigation/survey/interference_problem.hpp"
#include "hddcal/core/calibration.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/survey/survey.hpp"

namespace hddcal {
namespace {

using detail::FitMagnetometer;
using detail::InterferenceProblem;

/// What a mode uses, resolved against the unit and the reference.
struct ModeUse {
  InterferenceMode mode;
  bool difference, reference;
};

ModeUse resolve_mode(InterferenceMode mode, std::size_t magnetometers, bool have_reference) {
  switch (mode) {
    case InterferenceMode::Dual:
      if (magnetometers < 2) throw ArgumentError("interference dual: the unit has one magnetometer (use msa)");
      return {mode, true, false};
    case InterferenceMode::Msa:
      if (!have_reference)
        throw ArgumentError("interference msa: a reference field is needed (the site's reference)");
      return {mode, false, true};
    case InterferenceMode::Auto:
      if (magnetometers < 2 && !have_reference)
        throw ArgumentError(
            "interference auto: one magnetometer and no reference field: nothing tells the interference "
            "(give the site's reference for multi-station analysis)");
      if (magnetometers < 2) return {InterferenceMode::Msa, false, true};
      return {mode, true, have_reference};
    case InterferenceMode::Off: break;
  }
  return {InterferenceMode::Off, false, false};
}

/// The fit's magnetometers, their axial blocks and the terms' names and priors.
struct FitLayout {
  std::vector<FitMagnetometer> mags;
  std::vector<int> block_sizes;
  std::vector<std::string> axial_names, axial_units;
  std::vector<double> axial_prior;
  std::vector<std::size_t> fit_of_triad;  ///< per triad the fit magnetometer (npos: the accelerometer)
};

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

FitLayout fit_layout(const std::vector<Triad>& triads, const std::vector<std::vector<Eigen::Vector3d>>& r,
                     const ModeUse& use, const InterferenceOptions& o) {
  FitLayout l;
  std::vector<std::size_t> mag;
  for (std::size_t k = 0; k < triads.size(); ++k)
    if (triads[k].kind == TriadKind::Magnetometer) mag.push_back(k);
  l.fit_of_triad.assign(triads.size(), kNone);
  auto coefficients = [&](std::size_t k) {
    return o.bha ? o.bha->axial_coefficients(triads[k].name) : Eigen::VectorXd::Ones(1);
  };
  for (std::size_t j = 0; j < (use.difference ? mag.size() : 1); ++j) {
    FitMagnetometer m;
    m.name = use.difference ? triads[mag[j]].name : std::string("magnetometers' mean");
    m.axial = Eigen::VectorXd::Zero(o.bha ? o.bha->num_poles() : 1);
    const std::vector<std::size_t> members = use.difference ? std::vector<std::size_t>{mag[j]} : mag;
    for (std::size_t k : members) m.axial += coefficients(k) / static_cast<double>(members.size());
    for (std::size_t k : members) l.fit_of_triad[k] = j;
    for (std::size_t i = 0; i < r.size(); ++i) {
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      for (std::size_t k : members) b += r[i][k];
      m.readings.push_back(b / static_cast<double>(members.size()));
    }
    m.axial_block = o.bha ? 0 : j;
    if (!o.bha) {
      l.block_sizes.push_back(1);
      l.axial_names.push_back(m.name + " axial");
      l.axial_units.emplace_back("nT");
      l.axial_prior.push_back(o.axial_prior_nT);
    }
    l.mags.push_back(std::move(m));
  }
  if (o.bha) {  // one block of the poles; each pole's prior by its field at the nearest magnetometer
    l.block_sizes.push_back(o.bha->num_poles());
    l.axial_names = o.bha->pole_names();
    for (int p = 0; p < o.bha->num_poles(); ++p) {
      double nearest = 0;
      for (std::size_t k : mag) nearest = std::max(nearest, std::abs(coefficients(k)[p]));
      l.axial_units.emplace_back("nT·m²");
      l.axial_prior.push_back(o.axial_prior_nT / nearest);
    }
  }
  return l;
}

}  // namespace

const char* to_string(InterferenceMode m) {
  switch (m) {
    case InterferenceMode::Auto: return "auto";
    case InterferenceMode::Dual: return "dual";
    case InterferenceMode::Msa: return "msa";
    case InterferenceMode::Off: break;
  }
  return "off";
}

std::optional<InterferenceMode> interference_mode_from_string(const std::string& text) {
  for (auto m : {InterferenceMode::Auto, InterferenceMode::Dual, InterferenceMode::Msa, InterferenceMode::Off})
    if (text == to_string(m)) return m;
  return std::nullopt;
}

void ReferencePrior::validate() const {
  if (!(field_nT >= 10000 && field_nT <= 100000))
    throw ArgumentError("reference prior: the total field must lie in 10 000…100 000 nT");
  if (!(std::abs(dip_rad) <= kPi / 2)) throw ArgumentError("reference prior: the dip must lie in ±90°");
  if (!(field_sigma_nT > 0) || !(dip_sigma_rad > 0) || !std::isfinite(field_sigma_nT) || !std::isfinite(dip_sigma_rad))
    throw ArgumentError("reference prior: the σ of the total field and of the dip must be > 0");
}

void InterferenceOptions::validate() const {
  auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v)) throw ArgumentError(fmt::format("interference: {} must be > 0", what));
  };
  positive(axial_prior_nT, "the axial prior σ");
  positive(cross_prior_nT, "the cross-axial prior σ");
  for (double s : {acc_sigma_mg, mag_sigma_nT, huber_sigma})
    if (!(s >= 0) || !std::isfinite(s)) throw ArgumentError("interference: a noise σ or the Huber threshold must be ≥ 0");
  if (!(determined_ratio > 0 && determined_ratio < 1))
    throw ArgumentError("interference: the determined ratio must lie in (0, 1)");
  if (max_iterations < 1) throw ArgumentError("interference: at least one iteration");
  for (const auto& D : constant_field_covariance_H)
    if (!D.allFinite() || D.diagonal().minCoeff() < 0)
      throw ArgumentError("interference: a constant field's covariance must be finite with no negative variance");
  if (bha) bha->validate();
}

Eigen::Vector3d InterferenceEstimate::field_at(std::size_t k) const {
  if (empty() || k >= field_map.size()) return Eigen::Vector3d::Zero();
  return field_map[k] * theta;
}

std::vector<Eigen::Vector3d> InterferenceEstimate::correction() const {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t k = 0; k < field_map.size(); ++k) out.push_back(field_at(k));
  return out;
}

double InterferenceEstimate::mean_axial_sigma_nT() const {
  if (empty()) return 0.0;
  Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(theta.size());
  int mags = 0;
  for (const auto& m : field_map)
    if (!m.isZero()) r += m.row(0), ++mags;
  if (mags == 0) return 0.0;
  r /= mags;
  return std::sqrt(std::max(0.0, (r * covariance * r.transpose()).value()));
}

namespace {

/// The covariance of the global blocks (θ, field, gravity), the stations marginalised and the
/// rejected ones left out.
Eigen::MatrixXd global_covariance_of(InterferenceProblem& problem, const detail::RobustFit& fit, double huber,
                                     const FitLayout& l) {
  problem.omit_rejected(true);
  problem.build(fit.sigma, {huber, fit.rejected});
  std::vector<std::string> names;
  for (const auto& n : l.axial_names) names.push_back(n);
  for (const auto& m : l.mags) names.push_back(m.name + " cross (y)"), names.push_back(m.name + " cross (z)");
  names.insert(names.end(), {"Btotal", "dip", "gravity"});
  std::vector<double*> shots;
  std::vector<std::vector<std::string>> shot_names;
  const auto& rej = fit.rejected;
  for (std::size_t i = 0; i < problem.orientations().size(); ++i) {
    if (!rej.empty() && std::any_of(rej[i].begin(), rej[i].end(), [](bool b) { return b; })) continue;
    shots.push_back(const_cast<double*>(problem.orientations()[i].data()));
    shot_names.push_back({fmt::format("station {} azimuth", i), fmt::format("station {} pitch", i),
                          fmt::format("station {} roll", i)});
  }
  return detail::schur_covariance_or_throw(problem.problem(), problem.global_blocks(), names, shots, shot_names);
}

/// Why the run cannot tell an axial or a cross-axial term, from its geometry.
struct RunGeometry {
  double max_axial_cos = 0.0;  ///< max over stations |cos| of the axis against the field
  double roll_resultant = 0.0;  ///< |mean of e^{i roll}|: 1 = one roll throughout
};

RunGeometry run_geometry(const InterferenceProblem& p) {
  RunGeometry g;
  const double I = p.field()[1];
  double cs = 0, sn = 0;
  for (const auto& o : p.orientations()) {
    const Eigen::Matrix3d C = housing_from_nav(o[0], o[1], o[2]);
    g.max_axial_cos = std::max(g.max_axial_cos, std::abs(C(0, 0) * std::cos(I) + C(0, 2) * std::sin(I)));
    cs += std::cos(o[2]), sn += std::sin(o[2]);
  }
  g.roll_resultant = std::hypot(cs, sn) / static_cast<double>(p.orientations().size());
  return g;
}

/// Why the run cannot tell an axial term: the codes and the same for people.
struct Why {
  std::vector<UndeterminedReason> reasons;
  std::string text;
};

Why why_axial(const ModeUse& use, const RunGeometry& g) {
  Why w;
  const auto add = [&](UndeterminedReason r, const std::string& text) {
    w.reasons.push_back(r);
    w.text += (w.text.empty() ? "" : "; ") + text;
  };
  if (use.difference)
    add(UndeterminedReason::DifferenceOnly, "the magnetometers' difference fixes only the difference of their axial fields");
  if (!use.reference) {
    add(UndeterminedReason::NeedsReference,
        "their common part needs the reference field (mode auto or msa with the site's reference)");
    return w;
  }
  const double within = 90.0 - rad2deg(std::acos(std::min(g.max_axial_cos, 1.0)));
  add(UndeterminedReason::AxisAcrossTheField,
      fmt::format("the axis stays within {:.0f}° of perpendicular to the field at every station, so |B| and the dip "
                  "hardly see an axial field (a level bore heading magnetic East or West)",
                  within));
  return w;
}

Why why_cross(const RunGeometry& g) {
  return {{UndeterminedReason::RollTooUniform},
          fmt::format("the roll varies too little over the stations (mean resultant {:.2f}) to tell a cross-axial "
                      "field from the Earth's",
                      g.roll_resultant)};
}

/// The share of the constant fields the readings carry besides the interference (the
/// calibration's offset errors d_k, covariance D_k per triad) in θ: the fit takes them for
/// interference, δθ = (Σ_k M_kᵀ M_k)⁻¹ Σ_k M_kᵀ d_k with M_k each triad's field map, so
/// Cov = Σ_k G_k D_k G_kᵀ, G_k = (Σ_j M_jᵀ M_j)⁻¹ M_kᵀ. Zero where none are given.
Eigen::MatrixXd calibration_share(const std::vector<Eigen::MatrixXd>& maps, const std::vector<Eigen::Matrix3d>& D,
                                  Eigen::Index n_theta) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n_theta, n_theta);
  if (D.empty()) return out;
  Eigen::MatrixXd MtM = Eigen::MatrixXd::Zero(n_theta, n_theta);
  for (const auto& M : maps) MtM += M.transpose() * M;
  const Eigen::MatrixXd inv = MtM.completeOrthogonalDecomposition().pseudoInverse();
  for (std::size_t k = 0; k < maps.size() && k < D.size(); ++k) {
    const Eigen::MatrixXd G = inv * maps[k].transpose();
    out += G * D[k] * G.transpose();
  }
  return out;
}

/// The terms of θ and the field with their σ, priors and whether the run determines them.
void add_terms(InterferenceEstimate& e, const Eigen::MatrixXd& cov, const FitLayout& l, const ModeUse& use,
               const InterferenceOptions& o, const std::optional<ReferencePrior>& reference,
               const InterferenceProblem& p) {
  const RunGeometry g = run_geometry(p);
  const Eigen::Index n_theta = e.theta.size();
  const Eigen::MatrixXd cal = calibration_share(e.field_map, o.constant_field_covariance_H, n_theta);
  // The run's σ decides whether a term is determined; the calibration's share is added after.
  auto add = [&](InterferenceTermKind kind, std::string triad, std::string name, std::string unit, double value,
                 Eigen::Index j, double scale, double prior, Why why) {
    InterferenceTerm t{kind, std::move(triad), std::move(name), std::move(unit), value * scale,
                       std::sqrt(std::max(cov(j, j), 0.0)) * scale, 0.0, prior * scale, true, {}, {}};
    t.determined = prior <= 0 || t.sigma <= o.determined_ratio * t.prior_sigma;
    if (j < n_theta) {
      t.sigma_calibration = std::sqrt(std::max(cal(j, j), 0.0)) * scale;
      t.sigma = std::hypot(t.sigma, t.sigma_calibration);
    }
    if (!t.determined) t.reasons = std::move(why.reasons), t.why = std::move(why.text);
    e.terms.push_back(std::move(t));
  };
  Eigen::Index j = 0;
  for (std::size_t a = 0; a < l.axial_names.size(); ++a, ++j)
    add(o.bha ? InterferenceTermKind::Pole : InterferenceTermKind::MagnetometerAxial,
        o.bha ? std::string() : l.mags[a].name, l.axial_names[a], l.axial_units[a], e.theta[j], j, 1.0,
        l.axial_prior[a], why_axial(use, g));
  for (const auto& m : l.mags)
    for (const char* axis : {"y", "z"}) {
      add(InterferenceTermKind::CrossAxial, m.name, fmt::format("{} cross ({})", m.name, axis), "nT", e.theta[j], j,
          1.0, o.cross_prior_nT, why_cross(g));
      ++j;
    }
  // The axial field at each magnetometer, the terms' combination a correction uses: determined
  // even where the poles one by one are not (the magnetometers' mean tells only their sum).
  Eigen::VectorXd prior_var = Eigen::VectorXd::Zero(n_theta);
  for (Eigen::Index a = 0; a < n_theta; ++a) prior_var[a] = std::pow(e.terms[static_cast<std::size_t>(a)].prior_sigma, 2);
  for (std::size_t k = 0; k < e.field_map.size(); ++k) {
    const Eigen::RowVectorXd row = e.field_map[k].row(0);
    if (row.isZero()) continue;
    InterferenceTerm t{InterferenceTermKind::AxialField, e.triads[k], e.triads[k] + " axial field", "nT",
                       row.dot(e.theta),
                       std::sqrt(std::max((row * cov.topLeftCorner(n_theta, n_theta) * row.transpose()).value(), 0.0)),
                       0.0, std::sqrt(row.cwiseAbs2().dot(prior_var)), true, {}, {}};
    t.determined = t.sigma <= o.determined_ratio * t.prior_sigma;
    t.sigma_calibration = std::sqrt(std::max((row * cal * row.transpose()).value(), 0.0));
    t.sigma = std::hypot(t.sigma, t.sigma_calibration);
    if (!t.determined) {
      Why w = why_axial(use, g);
      t.reasons = std::move(w.reasons), t.why = std::move(w.text);
    }
    e.terms.push_back(std::move(t));
  }
  const bool ref = use.reference && reference;
  add(InterferenceTermKind::FieldTotal, "", "Btotal", "nT", p.field()[0], j, 1.0, ref ? reference->field_sigma_nT : 0.0, {});
  add(InterferenceTermKind::Dip, "", "dip", "deg", p.field()[1], j + 1, rad2deg(1.0), ref ? reference->dip_sigma_rad : 0.0, {});
  add(InterferenceTermKind::Gravity, "", "gravity", "mg", p.gravity(), j + 2, 1.0, 0.0, {});
  for (const auto& t : e.terms)
    if (!t.determined)
      e.notes.push_back(fmt::format("{} is not determined by the run (σ {:.4g} {} of the prior's {:.4g}): {}", t.name,
                                    t.sigma, t.unit, t.prior_sigma, t.why));
}

/// Per triad the 3 × θ map ΔB_H = map θ.
std::vector<Eigen::MatrixXd> field_maps(const std::vector<Triad>& triads, const FitLayout& l,
                                        const InterferenceOptions& o) {
  const Eigen::Index n_axial = static_cast<Eigen::Index>(l.axial_names.size());
  const Eigen::Index n = n_axial + 2 * static_cast<Eigen::Index>(l.mags.size());
  std::vector<Eigen::MatrixXd> out;
  for (std::size_t k = 0; k < triads.size(); ++k) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3, n);
    const std::size_t f = l.fit_of_triad[k];
    if (f != kNone) {
      if (o.bha) M.row(0).head(n_axial) = o.bha->axial_coefficients(triads[k].name).transpose();
      else M(0, static_cast<Eigen::Index>(l.mags[f].axial_block)) = 1.0;
      M(1, n_axial + 2 * static_cast<Eigen::Index>(f)) = 1.0;
      M(2, n_axial + 2 * static_cast<Eigen::Index>(f) + 1) = 1.0;
    }
    out.push_back(std::move(M));
  }
  return out;
}

/// How each station fitted; a note for each outlier.
void add_station_fits(InterferenceEstimate& e, const detail::StepNorms& norms, const detail::RobustFit& fit,
                      double huber, const std::vector<std::string>& labels) {
  for (std::size_t i = 0; i < norms.size(); ++i) {
    InterferenceStationFit s;
    s.label = i < labels.size() ? labels[i] : std::to_string(i);
    s.residual_sigma = *std::max_element(norms[i].begin(), norms[i].end());
    s.weight = huber > 0 && s.residual_sigma > huber ? huber / s.residual_sigma : 1.0;
    s.rejected = !fit.rejected.empty() && std::any_of(fit.rejected[i].begin(), fit.rejected[i].end(), [](bool b) { return b; });
    if (s.rejected) s.weight *= detail::kRejectedWeight;
    s.outlier = s.residual_sigma > kOutlierSigma;
    if (s.outlier)
      e.notes.push_back(fmt::format("station {}: residual {:.1f}σ, weight {:.2g}{}", s.label, s.residual_sigma,
                                    s.weight, s.rejected ? " (rejected)" : ""));
    e.stations.push_back(std::move(s));
  }
}

/// A model that fits leaves whitened residual norms of 3 components whose median is
/// √(χ²₃ median) = 1.54; beyond this the readings are not of the model (a calibration of
/// another unit or none, an offset moved) whatever a few bad stations do.
constexpr double kMismatchMedianSigma = 4.0;
/// More stations than this fraction beyond kRejectSigma: the run, not a station, is wrong.
constexpr double kMaxRejectedFraction = 0.25;
/// A noise σ estimated beyond this multiple of the sensor kind's typical noise (20 mg, 200 nT)
/// is a misfit the σ has absorbed, not noise.
constexpr double kMaxNoiseOfTypical = 20.0;

/// Refuses a fit whose readings do not fit the model: InconsistentError naming the triad, its
/// median residual in its unit and in σ, and the likely cause.
void check_fit(const detail::StepNorms& norms, const detail::RobustFit& fit, const std::vector<Triad>& fit_triads,
               const InterferenceOptions& o) {
  const std::size_t n = norms.size();
  for (std::size_t k = 0; k < fit_triads.size(); ++k) {
    std::vector<double> v;
    std::size_t beyond = 0;
    for (const auto& station : norms) v.push_back(station[k]), beyond += station[k] > detail::kRejectSigma;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n / 2), v.end());
    const double median = v[n / 2];
    const Triad& t = fit_triads[k];
    const double sigma = fit.sigma[k];
    const bool given = t.kind == TriadKind::Accelerometer ? o.acc_sigma_mg > 0 : o.mag_sigma_nT > 0;
    const char* cause = "the calibration of another unit, or none, or one whose offsets have moved?";
    if (median > kMismatchMedianSigma || static_cast<double>(beyond) > kMaxRejectedFraction * static_cast<double>(n))
      throw InconsistentError(fmt::format(
          "interference: the readings do not fit the run's model: {} median residual {:.3g} {} ({:.0f}σ of its noise "
          "{:.3g} {}), {} of {} stations beyond {:g}σ: {}",
          t.name, median * sigma, t.unit(), median, sigma, t.unit(), beyond, n, detail::kRejectSigma, cause));
    if (!given && sigma > kMaxNoiseOfTypical * typical_noise(t.kind))
      throw InconsistentError(fmt::format(
          "interference: the readings do not fit the run's model: {} scatters {:.3g} {} about it, {:.0f}× a typical "
          "sensor's noise: {}",
          t.name, sigma, t.unit(), sigma / typical_noise(t.kind), cause));
  }
}

/// Per triad the RMS per component of its fit's whitened residuals over the stations not
/// rejected (inliers within kOutlierSigma), for the degrees of freedom the fit took (n/(n − p):
/// each station's orientation takes 3 of its residuals), at least 1.
std::vector<double> noise_scales(const detail::StepNorms& norms, const FitLayout& l, std::size_t n_triads,
                                 double dof_scale) {
  const auto ssr = detail::inlier_ssr(norms, kOutlierSigma);
  std::vector<double> per_fit;
  for (const auto& [sum, count] : ssr)
    per_fit.push_back(count > 0 ? std::max(1.0, std::sqrt(sum / (3.0 * count) * dof_scale)) : 1.0);
  std::vector<double> out(n_triads, 1.0);
  for (std::size_t k = 0; k < n_triads; ++k) {
    const std::size_t f = l.fit_of_triad[k];
    out[k] = f == kNone ? per_fit[0] : per_fit[f + 1];
  }
  return out;
}

void check_readings(const std::vector<Triad>& triads, const std::vector<std::vector<Eigen::Vector3d>>& r) {
  if (triads.empty() || triads.front().kind != TriadKind::Accelerometer)
    throw ArgumentError("interference: the accelerometer must be the first triad");
  if (r.size() < 3) throw ArgumentError("interference: a run of at least 3 stations is needed");
  for (const auto& station : r) {
    if (station.size() != triads.size()) throw ArgumentError("interference: one reading per triad at every station");
    for (const auto& v : station)
      if (!v.allFinite()) throw ArgumentError("interference: a reading is not finite");
  }
}

}  // namespace

InterferenceEstimate estimate_interference(const std::vector<Triad>& triads,
                                           const std::vector<std::vector<Eigen::Vector3d>>& readings_H,
                                           const std::optional<ReferencePrior>& reference,
                                           const InterferenceOptions& options, const std::vector<std::string>& labels) {
  options.validate();
  if (reference) reference->validate();
  InterferenceEstimate e;
  if (options.mode == InterferenceMode::Off) return e;
  check_readings(triads, readings_H);
  std::size_t n_mag = 0;
  for (const auto& t : triads) n_mag += t.kind == TriadKind::Magnetometer;
  const ModeUse use = resolve_mode(options.mode, n_mag, reference.has_value());
  const FitLayout layout = fit_layout(triads, readings_H, use, options);
  std::vector<Eigen::Vector3d> gravity;
  for (const auto& station : readings_H) gravity.push_back(station[0]);
  InterferenceProblem problem(gravity, layout.mags, layout.block_sizes,
                              use.reference ? reference : std::optional<ReferencePrior>{}, layout.axial_prior,
                              options.cross_prior_nT);
  // The driver's noise groups: the accelerometer, then the fit's magnetometers.
  std::vector<Triad> fit_triads{triads.front()};
  for (const auto& m : layout.mags) fit_triads.push_back({m.name, TriadKind::Magnetometer});
  detail::RobustFitOptions fit_options;
  for (const auto& t : fit_triads)
    fit_options.groups.push_back(detail::triad_noise_group(
        t.kind, t.kind == TriadKind::Accelerometer ? options.acc_sigma_mg : options.mag_sigma_nT));
  fit_options.huber_sigma = options.huber_sigma;
  fit_options.max_iterations = options.max_iterations;
  fit_options.stop = options.stop;
  const detail::RobustFit fit = detail::fit_robustly(problem, fit_options, "interference estimate");
  const detail::StepNorms norms = problem.step_residual_norms();
  check_fit(norms, fit, fit_triads, options);
  const double n_res = static_cast<double>(problem.num_residuals());
  e.noise_scale = noise_scales(norms, layout, triads.size(),
                               n_res / std::max(n_res - static_cast<double>(problem.num_parameters()), 1.0));
  e.mode = use.mode;
  e.iterations = fit.iterations;
  for (const auto& t : triads) e.triads.push_back(t.name);
  e.theta = problem.theta();
  e.field_nT = problem.field()[0], e.dip_rad = problem.field()[1], e.gravity_mg = problem.gravity();
  e.acc_sigma_mg = fit.sigma[0];
  e.mag_sigma_nT = fit.sigma[1] * (use.difference ? 1.0 : std::sqrt(static_cast<double>(n_mag)));
  const Eigen::MatrixXd cov = global_covariance_of(problem, fit, options.huber_sigma, layout);
  const Eigen::Index n_theta = e.theta.size();
  e.covariance = cov.topLeftCorner(n_theta, n_theta);
  e.field_map = field_maps(triads, layout, options);
  add_terms(e, cov, layout, use, options, reference, problem);
  add_station_fits(e, norms, fit, options.huber_sigma, labels);
  return e;
}

const char* to_string(InterferenceTermKind k) {
  switch (k) {
    case InterferenceTermKind::Pole: return "pole";
    case InterferenceTermKind::MagnetometerAxial: return "axial";
    case InterferenceTermKind::CrossAxial: return "cross_axial";
    case InterferenceTermKind::AxialField: return "axial_field";
    case InterferenceTermKind::FieldTotal: return "btotal";
    case InterferenceTermKind::Dip: return "dip";
    case InterferenceTermKind::Gravity: return "gravity";
  }
  return "?";
}

const char* to_string(UndeterminedReason r) {
  switch (r) {
    case UndeterminedReason::DifferenceOnly: return "difference_only";
    case UndeterminedReason::NeedsReference: return "needs_reference";
    case UndeterminedReason::AxisAcrossTheField: return "axis_across_the_field";
    case UndeterminedReason::RollTooUniform: return "roll_too_uniform";
  }
  return "?";
}

}  // namespace hddcal
