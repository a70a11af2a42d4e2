// The magnetic tracker: dipole inversion, then Levenberg–Marquardt (ceres::TinySolver, made
// for small dense problems) over both magnetometers.
#include "hddcal/navigation/tracking/tracking.hpp"

#include <Eigen/Cholesky>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/enum_names.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {
namespace {

template <typename T>
Vector3<T> dipole(const Eigen::Vector3d& m, const Vector3<T>& r) {
  const T d = r.norm();
  const Vector3<T> u = r / d;
  const Vector3<T> mt = m.cast<T>();
  return (T(3.0) * mt.dot(u) * u - mt) * (T(100.0) / (d * d * d));
}

// Residuals over every magnetometer k (positions p_k and coil fields B_k in N, nT):
// e_k = B_model(p_k − r) − B_k for the coil at r, whitened: res = W e with W = L⁻¹ for the
// coil fields' covariance L Lᵀ in N (W = I/σ for independent noise σ).
struct DipoleFit {
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 3 };
  std::vector<Eigen::Vector3d> p, B;
  Eigen::Vector3d m;
  Eigen::MatrixXd W;
  int NumResiduals() const { return static_cast<int>(3 * p.size()); }
  template <typename T>
  bool operator()(const T* r, T* res) const {
    const Vector3<T> c(r[0], r[1], r[2]);
    std::vector<T> e(3 * p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      const Vector3<T> ek = dipole(m, Vector3<T>(p[k].cast<T>() - c)) - B[k].cast<T>();
      for (int a = 0; a < 3; ++a) e[3 * k + static_cast<std::size_t>(a)] = ek[a];
    }
    for (Eigen::Index i = 0; i < W.rows(); ++i) {
      T acc(0.0);
      for (Eigen::Index j = 0; j <= i; ++j) acc += T(W(i, j)) * e[static_cast<std::size_t>(j)];  // W lower-triangular
      res[i] = acc;
    }
    return true;
  }
  /// The unwhitened residuals at r (nT).
  Eigen::VectorXd raw(const Eigen::Vector3d& r) const {
    Eigen::VectorXd e(3 * static_cast<Eigen::Index>(p.size()));
    for (std::size_t k = 0; k < p.size(); ++k) e.segment<3>(3 * static_cast<Eigen::Index>(k)) = dipole(m, Eigen::Vector3d(p[k] - r)) - B[k];
    return e;
  }
};

// Closed-form inversion of one dipole reading: the offsets d (coil → sensor) that explain B.
// With q = (B·m̂)/|B| and c = cos²θ (θ between d and m): q²(1 + 3c) = (3c − 1)², then
// ρ³ = 100 |m| √(1 + 3c) / |B| and d̂ ∥ ±(B ρ³/100 + m).
std::vector<Eigen::Vector3d> invert_dipole(const Eigen::Vector3d& B, const Eigen::Vector3d& m) {
  const double q = B.dot(m) / (B.norm() * m.norm());
  const double bq = 6.0 + 3.0 * q * q, disc = std::max(0.0, bq * bq - 36.0 * (1.0 - q * q));
  double c = 1.0;
  for (double root : {(bq + std::sqrt(disc)) / 18.0, (bq - std::sqrt(disc)) / 18.0})
    if (root >= -1e-12 && root <= 1.0 + 1e-12 && (3.0 * root - 1.0) * q >= -1e-9) c = std::clamp(root, 0.0, 1.0);
  const double rho = std::cbrt(100.0 * m.norm() * std::sqrt(1.0 + 3.0 * c) / B.norm());
  const Eigen::Vector3d v = B * (rho * rho * rho / 100.0) + m;
  std::vector<Eigen::Vector3d> out;
  if (v.norm() > 0.1 * m.norm()) {
    out.push_back(rho * v.normalized());
    out.push_back(-rho * v.normalized());
  } else {  // near the dipole's equator: d̂ ⊥ m, direction unknown in that plane
    const Eigen::Vector3d a = m.unitOrthogonal(), b = m.normalized().cross(a);
    for (int i = 0; i < 8; ++i) out.push_back(rho * (std::cos(i * kPi / 4) * a + std::sin(i * kPi / 4) * b));
  }
  return out;
}

}  // namespace

Eigen::Vector3d dipole_field(const Eigen::Vector3d& moment, const Eigen::Vector3d& r) {
  return dipole<double>(moment, r);
}

const char* to_string(FixQuality q) {
  static constexpr detail::EnumNames<FixQuality, 3> kNames{
      {{FixQuality::Ok, "ok"}, {FixQuality::Ambiguous, "ambiguous"}, {FixQuality::PoorFit, "poor_fit"}}};
  return detail::enum_name(kNames, q);
}

void TrackingOptions::validate() const {
  constexpr double kMaxPositionM = 100.0, kMaxGuessM = 1000.0;  // a unit is metres long; the tracker's range is ~40 m
  for (const auto& p : mag_positions_H)
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxPositionM)
      throw ArgumentError(fmt::format("tracking: a magnetometer position must be finite and within {:g} m", kMaxPositionM));
  if (initial_N && (!initial_N->allFinite() || initial_N->norm() > kMaxGuessM))
    throw ArgumentError(fmt::format("tracking: the first guess must be finite and within {:g} m", kMaxGuessM));
  if (!(coil_noise_nT > 0) || !std::isfinite(coil_noise_nT))
    throw ArgumentError("tracking: the coil noise must be a finite number > 0 nT");
  if (max_iterations < 1) throw ArgumentError("tracking: at least one iteration");
  for (double v : {mirror_separation, ambiguity_chi2, poor_fit_sigma})
    if (!(v > 0) || !std::isfinite(v)) throw ArgumentError("tracking: the thresholds must be finite numbers > 0");
}

namespace {

/// The whitening of the fit's residuals: the coil readings' covariance carried into N
/// (T = blockdiag(N_H M_k)), else the coil noise per component.
Eigen::MatrixXd whitening(const std::vector<Triad>& triads, const std::vector<std::size_t>& mags,
                          const std::vector<Eigen::Vector3d>& earth, const Calibration* cal,
                          const TrackingOptions& options, const Eigen::Matrix3d& N_H) {
  const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(mags.size());
  if (!options.coil_covariance) {
    if (!(options.coil_noise_nT > 0)) throw ArgumentError("tracking: the coil noise must be positive");
    return Eigen::MatrixXd::Identity(n3, n3) / options.coil_noise_nT;
  }
  const Eigen::MatrixXd& S = *options.coil_covariance;
  if (S.rows() != n3 || S.cols() != n3)
    throw ArgumentError(fmt::format("tracking: the coil covariance is {}×{}, {}×{} expected", S.rows(), S.cols(), n3, n3));
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(n3, n3);
  for (std::size_t k = 0; k < mags.size(); ++k) {
    const Eigen::Matrix3d M = cal ? cal->triad(triads[mags[k]].name).differential_correction(earth[mags[k]])
                                  : Eigen::Matrix3d::Identity();
    T.block<3, 3>(3 * static_cast<Eigen::Index>(k), 3 * static_cast<Eigen::Index>(k)) = N_H * M;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(T * S * T.transpose());
  if (llt.info() != Eigen::Success) throw ArgumentError("tracking: the coil covariance is not positive definite");
  return llt.matrixL().solve(Eigen::MatrixXd::Identity(n3, n3));
}

struct DipoleSolution {
  Eigen::Vector3d r;
  double cost;
};

/// The dipole fit from every start, the solutions best first; SolverError when none converged.
std::vector<DipoleSolution> solve_dipole(const DipoleFit& fit, const std::vector<Eigen::Vector3d>& starts,
                                         const TrackingOptions& options) {
  ceres::TinySolverAutoDiffFunction<DipoleFit, Eigen::Dynamic, 3> f(fit);
  ceres::TinySolver<decltype(f)> solver;
  solver.options.max_num_iterations = options.max_iterations;
  solver.options.gradient_tolerance = 1e-14;
  solver.options.parameter_tolerance = 1e-12;
  std::vector<DipoleSolution> sols;
  for (const auto& s : starts) {
    Eigen::Vector3d r = s;
    const auto& summary = solver.Solve(f, &r);
    if (r.allFinite() && std::isfinite(summary.final_cost)) sols.push_back({r, summary.final_cost});
  }
  if (sols.empty()) throw SolverError("tracking: the dipole fit failed");
  std::sort(sols.begin(), sols.end(), [](const auto& a, const auto& b) { return a.cost < b.cost; });
  return sols;
}

}  // namespace

CoilFix locate_coil(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& earth,
                    const std::vector<Eigen::Vector3d>& coil, const Eigen::Vector3d& moment_N,
                    const Calibration* cal, const TrackingOptions& options) {
  options.validate();
  if (!moment_N.allFinite() || !(moment_N.norm() > 0))
    throw ArgumentError("tracking: the coil moment must be finite and not zero");
  std::vector<std::size_t> mags;
  for (std::size_t k = 0; k < triads.size(); ++k)
    if (triads[k].kind == TriadKind::Magnetometer) mags.push_back(k);
  if (mags.empty() || coil.size() != mags.size() || options.mag_positions_H.size() < mags.size())
    throw ArgumentError(fmt::format("tracking: {} magnetometers, {} coil readings and {} positions: one of each per "
                                    "magnetometer is needed",
                                    mags.size(), coil.size(), options.mag_positions_H.size()));
  SurveyOptions corrected;
  corrected.interference_H = options.interference_H;
  const SurveyStation st = survey_station(triads, earth, cal, corrected);
  const Eigen::Matrix3d N_H = C_housing_nav(st.orientation).transpose();
  DipoleFit fit;
  fit.m = moment_N;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), mean_B = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < mags.size(); ++k) {
    // The coil field has no offset (half-difference): only the rotation is corrected, with the
    // sensor's slope at the Earth's field it rides on.
    const Eigen::Vector3d b_H =
        cal ? Eigen::Vector3d(cal->triad(triads[mags[k]].name).differential_correction(earth[mags[k]]) * coil[k])
            : coil[k];
    fit.B.push_back(N_H * b_H);
    fit.p.push_back(N_H * options.mag_positions_H[k]);
    centre += fit.p.back();
    mean_B += fit.B.back();
  }
  centre /= static_cast<double>(mags.size());
  mean_B /= static_cast<double>(mags.size());
  fit.W = whitening(triads, mags, earth, cal, options, N_H);
  std::vector<Eigen::Vector3d> starts;
  if (options.initial_N) starts.push_back(*options.initial_N);
  else
    for (const auto& d : invert_dipole(mean_B, moment_N)) starts.push_back(centre - d);
  const std::vector<DipoleSolution> sols = solve_dipole(fit, starts, options);
  CoilFix fix;
  fix.position_N = sols[0].r;
  fix.range_m = (sols[0].r - centre).norm();
  fix.residual_nT = std::sqrt(fit.raw(sols[0].r).squaredNorm() / static_cast<double>(fit.NumResiduals()));
  fix.chi2 = 2.0 * sols[0].cost;
  fix.unit = st.orientation;
  // The mirrored solution (about the centre) fits as well: r and −r not told apart.
  for (std::size_t i = 1; i < sols.size(); ++i)
    if ((sols[i].r - sols[0].r).norm() > options.mirror_separation * fix.range_m &&
        2.0 * (sols[i].cost - sols[0].cost) < options.ambiguity_chi2)
      fix.ambiguous = true;
  // Poor: the whitened RMS residual beyond poor_fit_sigma.
  const bool poor = std::sqrt(fix.chi2 / static_cast<double>(fit.NumResiduals())) > options.poor_fit_sigma;
  fix.quality = fix.ambiguous ? FixQuality::Ambiguous : poor ? FixQuality::PoorFit : FixQuality::Ok;
  return fix;
}

}  // namespace hddcal
