#include "hddcal/navigation/tracking/fix_uncertainty.hpp"
#include "hddcal/navigation/horizontal_ellipse.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {
namespace {

/// Step of the central differences, as a fraction of each input's σ.
constexpr double kDerivativeStepOfSigma = 1e-2;

/// One scalar input: how to perturb it by ±h, and its σ.
struct Perturbation {
  double sigma;
  // Applies +h (sign 1) or −h (sign −1) to copies of the inputs.
  std::function<void(double, std::vector<Eigen::Vector3d>&, std::vector<Eigen::Vector3d>&, Eigen::Vector3d&,
                     Calibration&, TrackingOptions&)>
      apply;
};

/// The independent scalar inputs of a fix with their σ: the Earth-field readings, the coil
/// fields (unless their covariance is given), the moment's magnitude, the magnetometer positions.
std::vector<Perturbation> independent_inputs(std::size_t triads, std::size_t coils, const FixInputSigma& sigma) {
  std::vector<Perturbation> inputs;
  for (std::size_t k = 0; k < triads; ++k)
    for (int a = 0; a < 3; ++a)
      inputs.push_back({sigma.earth_noise[k], [k, a](double h, auto& e, auto&, auto&, auto&, auto&) { e[k][a] += h; }});
  if (!sigma.coil_covariance)
    for (std::size_t m = 0; m < coils; ++m)
      for (int a = 0; a < 3; ++a)
        inputs.push_back({sigma.coil_noise_nT, [m, a](double h, auto&, auto& c, auto&, auto&, auto&) { c[m][a] += h; }});
  if (sigma.moment_rel_sigma > 0)
    inputs.push_back({sigma.moment_rel_sigma, [](double h, auto&, auto&, auto& mo, auto&, auto&) { mo *= 1.0 + h; }});
  if (sigma.mag_position_sigma_m > 0)
    for (std::size_t m = 0; m < coils; ++m)
      for (int a = 0; a < 3; ++a)
        inputs.push_back({sigma.mag_position_sigma_m,
                          [m, a](double h, auto&, auto&, auto&, auto&, auto& o) { o.mag_positions_H[m][a] += h; }});
  return inputs;
}

/// The fix's position as a function of its inputs: central differences of locate_coil, the
/// perturbed fits started at the fix (the same branch).
struct FixDerivative {
  const std::vector<Triad>& triads;
  const std::vector<Eigen::Vector3d>& earth;
  const std::vector<Eigen::Vector3d>& coil;
  const Eigen::Vector3d& moment_N;
  const Calibration* cal;
  TrackingOptions start;

  Eigen::Vector3d operator()(const Perturbation& p, double h) const {
    std::vector<Eigen::Vector3d> e1 = earth, e2 = earth, c1 = coil, c2 = coil;
    Eigen::Vector3d m1 = moment_N, m2 = moment_N;
    Calibration k1 = cal ? *cal : Calibration{}, k2 = k1;
    TrackingOptions o1 = start, o2 = start;
    p.apply(h, e1, c1, m1, k1, o1);
    p.apply(-h, e2, c2, m2, k2, o2);
    const Eigen::Vector3d r1 = locate_coil(triads, e1, c1, m1, cal ? &k1 : nullptr, o1).position_N;
    const Eigen::Vector3d r2 = locate_coil(triads, e2, c2, m2, cal ? &k2 : nullptr, o2).position_N;
    return (r1 - r2) / (2 * h);
  }
  /// J S Jᵀ over inputs whose covariance S is given; `perturb(i, s)` the i-th of them.
  template <typename Make>
  Eigen::Matrix3d correlated(const Eigen::MatrixXd& S, const Make& perturb) const {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, S.rows());
    for (Eigen::Index i = 0; i < S.rows(); ++i) {
      const double s = std::sqrt(std::max(S(i, i), 0.0));
      if (s > 0) J.col(i) = (*this)(perturb(i, s), kDerivativeStepOfSigma * s);
    }
    return J * S * J.transpose();
  }
};

/// The correlated coil fields: J Σ Jᵀ over the stacked coil readings.
Eigen::Matrix3d coil_covariance_share(const FixDerivative& d, const Eigen::MatrixXd& S, std::size_t coils) {
  const auto nc = static_cast<Eigen::Index>(3 * coils);
  if (S.rows() != nc || S.cols() != nc) throw ArgumentError("fix_uncertainty: the coil covariance must be 3M × 3M");
  return d.correlated(S, [](Eigen::Index i, double s) {
    const auto m = static_cast<std::size_t>(i / 3);
    const int a = static_cast<int>(i % 3);
    return Perturbation{s, [m, a](double h, auto&, auto& c, auto&, auto&, auto&) { c[m][a] += h; }};
  });
}

/// The calibration: per triad J C Jᵀ over its [γ, δ, ε, o] (correlated within the triad).
Eigen::Matrix3d calibration_share(const FixDerivative& d, const std::vector<Triad>& triads, const Calibration& cal) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& triad : triads) {
    const TriadCalibration* t = cal.find(triad.name);
    if (!t || !t->covariance) continue;
    const auto index = static_cast<std::size_t>(t - cal.triads.data());
    cov += d.correlated(*t->covariance, [index](Eigen::Index q, double s) {
      return Perturbation{s, [index, q](double h, auto&, auto&, auto&, Calibration& c, auto&) {
                            auto& tc = c.triads[index];
                            if (q < 3) tc.angles_rad[q] += h;
                            else tc.offset[q - 3] += h;
                          }};
    });
  }
  return cov;
}

/// A further covariance of each Earth-field reading: per triad J S_k Jᵀ over its components.
Eigen::Matrix3d earth_covariance_share(const FixDerivative& d, const std::vector<Eigen::Matrix3d>& S) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < S.size(); ++k) {
    if (S[k].isZero(0.0)) continue;
    cov += d.correlated(S[k], [k](Eigen::Index a, double s) {
      return Perturbation{s, [k, a](double h, auto& e, auto&, auto&, auto&, auto&) { e[k][a] += h; }};
    });
  }
  return cov;
}

/// The result from the covariance: σ, the horizontal 95 % ellipse, the coil fields' SNR.
FixUncertainty uncertainty_of(const Eigen::Matrix3d& cov, const std::vector<Eigen::Vector3d>& coil,
                              const FixInputSigma& sigma) {
  FixUncertainty u;
  u.covariance_N = cov;
  u.sigma_N = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  const HorizontalEllipse ellipse = horizontal_ellipse_95(cov);
  u.ellipse_major_m = ellipse.major_m;
  u.ellipse_minor_m = ellipse.minor_m;
  u.ellipse_azimuth_deg = ellipse.azimuth_deg;
  double power = 0.0;
  for (const auto& c : coil) power += c.squaredNorm();
  const double noise = sigma.coil_covariance ? std::sqrt(sigma.coil_covariance->diagonal().mean()) : sigma.coil_noise_nT;
  u.snr = coil.empty() ? 0.0 : std::sqrt(power / static_cast<double>(coil.size())) / (noise * std::sqrt(3.0));
  return u;
}

}  // namespace

FixUncertainty fix_uncertainty(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& earth,
                               const std::vector<Eigen::Vector3d>& coil, const Eigen::Vector3d& moment_N,
                               const Calibration* cal, const TrackingOptions& options, const FixInputSigma& sigma,
                               const CoilFix& fix) {
  options.validate();
  if (sigma.earth_noise.size() != triads.size() ||
      (!sigma.earth_covariance.empty() && sigma.earth_covariance.size() != triads.size()))
    throw ArgumentError("fix_uncertainty: one Earth-field noise σ per triad is needed");
  FixDerivative derivative{triads, earth, coil, moment_N, cal, options};
  derivative.start.initial_N = fix.position_N;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : independent_inputs(triads.size(), coil.size(), sigma)) {
    if (!(p.sigma > 0)) continue;
    const Eigen::Vector3d d = derivative(p, kDerivativeStepOfSigma * p.sigma);
    cov += p.sigma * p.sigma * d * d.transpose();
  }
  if (sigma.coil_covariance) cov += coil_covariance_share(derivative, *sigma.coil_covariance, coil.size());
  if (cal && sigma.calibration) cov += calibration_share(derivative, triads, *cal);
  if (!sigma.earth_covariance.empty()) cov += earth_covariance_share(derivative, sigma.earth_covariance);
  return uncertainty_of(cov, coil, sigma);
}

const char* to_string(FixFlag f) {
  switch (f) {
    case FixFlag::LowSnr: return "low_snr";
    case FixFlag::EarthFieldQc: return "earth_field_qc";
    case FixFlag::Ambiguous: return "ambiguous";
    case FixFlag::PoorFit: return "poor_fit";
    case FixFlag::Uncalibrated: return "uncalibrated";
    case FixFlag::MagnetometersDisagree: return "magnetometers_disagree";
  }
  return "?";
}

namespace {
constexpr FixFlag kFlags[] = {FixFlag::LowSnr,  FixFlag::EarthFieldQc, FixFlag::Ambiguous,
                              FixFlag::PoorFit, FixFlag::Uncalibrated, FixFlag::MagnetometersDisagree};
}  // namespace

std::vector<FixFlag> FixFlags::list() const {
  std::vector<FixFlag> out;
  for (FixFlag f : kFlags)
    if (has(f)) out.push_back(f);
  return out;
}

std::string FixAssessment::reasons() const {
  std::string out;
  for (FixFlag f : flags.list()) {
    if (!out.empty()) out += ';';
    out += to_string(f);
  }
  return out.empty() ? "ok" : out;
}

std::string FixAssessment::detail() const {
  std::string out;
  const auto add = [&](const std::string& text) {
    if (!out.empty()) out += "; ";
    out += text;
  };
  if (has(FixFlag::LowSnr)) add(fmt::format("snr {:.3g} < {:g}", snr, min_snr));
  if (has(FixFlag::EarthFieldQc)) add(earth_field);
  if (has(FixFlag::Ambiguous)) add("r and -r fit alike");
  if (has(FixFlag::PoorFit)) add("residuals beyond the noise");
  if (has(FixFlag::Uncalibrated)) add("no calibration: the σ of an uncalibrated unit (misalignments to 3°)");
  if (has(FixFlag::MagnetometersDisagree))
    add(fmt::format("the magnetometers differ by {:.4g} nT across the axis (limit {:.3g} nT): another unit's calibration?",
                    magnetometer_difference_nT, magnetometer_limit_nT));
  return out;
}

FixAssessment assess_fix(const CoilFix& fix, const FixUncertainty* u, const SurveyStation* earth,
                         const SurveyOptions& reference, double min_snr) {
  FixAssessment a;
  a.min_snr = min_snr;
  const auto set = [&](FixFlag f) { a.flags.set(f); };
  if (u) {
    a.snr = u->snr;
    if (u->snr < min_snr) set(FixFlag::LowSnr);
  }
  if (earth && !earth->pass) {
    set(FixFlag::EarthFieldQc);
    a.earth_field = failed_checks(*earth, reference);
  }
  if (fix.quality == FixQuality::Ambiguous) set(FixFlag::Ambiguous);
  if (fix.quality == FixQuality::PoorFit) set(FixFlag::PoorFit);
  return a;
}

}  // namespace hddcal

namespace hddcal {

double magnetometer_difference_limit_nT(double mag_noise_nT) {
  // The difference of two readings' two cross-axial components: noise σ√2 per component.
  return std::hypot(kMaxCrossAxialDifference_nT, 5.0 * std::sqrt(2.0) * mag_noise_nT);
}

void check_magnetometers_agree(FixAssessment& a, const std::vector<Triad>& triads,
                               const std::vector<Eigen::Vector3d>& earth_H, double mag_noise_nT) {
  std::vector<const Eigen::Vector3d*> mags;
  for (std::size_t k = 0; k < triads.size() && k < earth_H.size(); ++k)
    if (triads[k].kind == TriadKind::Magnetometer) mags.push_back(&earth_H[k]);
  if (mags.size() < 2) return;
  const double d = (*mags[0] - *mags[1]).tail<2>().norm();
  const double limit = magnetometer_difference_limit_nT(mag_noise_nT);
  if (d <= limit) return;
  a.flags.set(FixFlag::MagnetometersDisagree);
  a.magnetometer_difference_nT = d;
  a.magnetometer_limit_nT = limit;
}

}  // namespace hddcal
