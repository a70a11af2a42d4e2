#include "hddcal/navigation/borepath/path_fusion.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"

namespace hddcal {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
using Index = Eigen::Index;

/// The smoother's state at station k, in the error model's unit-normal amplitudes:
///   x_k = [α (S: the systematic terms), W_k (3: Σ_i Σ_{j<k} ε_ij e_ij, the random terms' walk, m),
///          ε_k (R: station k's random amplitudes), ε_{k−1} (R)]
/// so that station k's position error is δr_k = G_k α + W_k + E*_k ε_k, and from k to k + 1
///   α' = α,   W' = W + E_k ε_k,   ε' ~ N(0, I) (new),   ε_prev' = ε_k.
/// ε_{k−1} is kept for a fix between stations k − 1 and k, which sees both stations' amplitudes.
struct Layout {
  Index S = 0, R = 0;
  Index d() const { return S + 3 + 2 * R; }
  Index walk() const { return S; }
  Index eps() const { return S + 3; }
  Index prev() const { return S + 3 + R; }
};

/// The path's error model per station in that state's terms.
struct ErrorStructure {
  Layout x;
  std::size_t n = 0;
  std::vector<MatX> G;        ///< 3 × S: column i = e*_ik + Σ_{j<k} e_ij of systematic term i (m)
  std::vector<MatX> G_omega;  ///< 3 × S: the systematic terms' ω_ik (rad)
  std::vector<MatX> E, E_star, E_omega;  ///< 3 × R: the random terms' e_ik, e*_ik (m), ω_ik (rad)
  std::vector<Mat3> walk_prior;          ///< Cov(W_k) = Σ_{j<k} E_j E_jᵀ (m²)
};

ErrorStructure structure_of(const std::vector<PathTermErrors>& terms, std::size_t n) {
  std::vector<const PathTermErrors*> sys, rnd;
  for (const auto& t : terms) {
    if (t.e.size() != n || t.e_star.size() != n || t.omega.size() != n)
      throw ArgumentError("fuse_fixes: the term errors are not of these stations");
    (t.propagation == Propagation::Random ? rnd : sys).push_back(&t);
  }
  ErrorStructure s;
  s.n = n;
  s.x.S = static_cast<Index>(sys.size());
  s.x.R = static_cast<Index>(rnd.size());
  s.G.assign(n, MatX(3, s.x.S));
  s.G_omega.assign(n, MatX(3, s.x.S));
  for (Index i = 0; i < s.x.S; ++i) {
    const PathTermErrors& t = *sys[static_cast<std::size_t>(i)];
    Vec3 sum = Vec3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      s.G[k].col(i) = sum + t.e_star[k];
      s.G_omega[k].col(i) = t.omega[k];
      sum += t.e[k];
    }
  }
  s.E.assign(n, MatX(3, s.x.R));
  s.E_star.assign(n, MatX(3, s.x.R));
  s.E_omega.assign(n, MatX(3, s.x.R));
  for (Index i = 0; i < s.x.R; ++i)
    for (std::size_t k = 0; k < n; ++k) {
      const PathTermErrors& t = *rnd[static_cast<std::size_t>(i)];
      s.E[k].col(i) = t.e[k];
      s.E_star[k].col(i) = t.e_star[k];
      s.E_omega[k].col(i) = t.omega[k];
    }
  s.walk_prior.assign(n, Mat3::Zero());
  for (std::size_t k = 1; k < n; ++k) s.walk_prior[k] = s.walk_prior[k - 1] + s.E[k - 1] * s.E[k - 1].transpose();
  return s;
}

/// F M: the rows of M (state × anything) carried from station k to k + 1 (E = E_k); the new
/// station's amplitudes get zero rows (their prior is added by the caller).
template <class M>
void carry_rows(M& m, const Layout& x, const MatX& E) {
  m.middleRows(x.walk(), 3) += E * m.middleRows(x.eps(), x.R);
  m.middleRows(x.prev(), x.R) = m.middleRows(x.eps(), x.R);
  m.middleRows(x.eps(), x.R).setZero();
}

/// Fᵀ M: the adjoint's rows carried back from station k + 1 to k (E = E_k).
template <class M>
void carry_back_rows(M& m, const Layout& x, const MatX& E) {
  m.middleRows(x.eps(), x.R) = E.transpose() * m.middleRows(x.walk(), 3) + m.middleRows(x.prev(), x.R);
  m.middleRows(x.prev(), x.R).setZero();
}

/// Each column of A (3 × c) crossed with v: the move ω × v of v turned by each ω.
MatX cross_columns(const MatX& A, const Vec3& v) {
  MatX out(3, A.cols());
  for (Index c = 0; c < A.cols(); ++c) out.col(c) = Vec3(A.col(c)).cross(v);
  return out;
}

/// Where a fix lies on the path: between stations a and a + 1, a fraction w of the course on.
struct FixPlace {
  std::size_t a = 0;
  double w = 0.0;
};

FixPlace place_of(const std::vector<BoreStation>& st, const PathFix& f) {
  const double md0 = st.front().md_m, md1 = st.back().md_m;
  if (!(f.md_m >= md0 - kMdRoundingM && f.md_m <= md1 + kMdRoundingM)) {  // within the rounding: that end
    const std::string what = fmt::format("the fix's md {} lies outside the stations' ({:g} to {:g} m)",
                                         f.md_text.empty() ? fmt::format("{:g}", f.md_m) : f.md_text, md0, md1);
    if (!f.source.empty()) throw InputError(f.source, static_cast<std::size_t>(f.line), static_cast<std::size_t>(f.md_column), what);
    throw ArgumentError(what);
  }
  const auto it = std::upper_bound(st.begin(), st.end(), f.md_m, [](double md, const BoreStation& s) { return md < s.md_m; });
  FixPlace p;
  p.a = std::min<std::size_t>(static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - st.begin() - 1, 0)), st.size() - 2);
  const double course = st[p.a + 1].md_m - st[p.a].md_m;
  p.w = course > 0 ? std::clamp((f.md_m - st[p.a].md_m) / course, 0.0, 1.0) : 0.0;
  return p;
}

/// A fix as a measurement of the state at the station where it is taken in (its step: a for a
/// fix at station a, a + 1 for one between a and a + 1):
///   z = p_survey(md) + rel − c = H x_step + n,   n ~ N(0, R)
/// with δr(md) + ω(md) × rel interpolated over the course, (1 − w) at a and w at a + 1:
///   H = [(1−w) G_a + w G_b + ω_sys × rel,  I,  step-station columns,  previous-station columns].
struct FixFunctional {
  FixPlace place;
  std::size_t step = 0;
  MatX H;      ///< 3 × d
  Mat3 noise;  ///< R: the tracker's covariance and the coil's own
  Vec3 z;      ///< p_survey(md) + rel − c
};

FixFunctional fix_functional(const ErrorStructure& s, const std::vector<BoreStation>& st,
                             const std::vector<Vec3>& position_N, const PathFix& f) {
  FixFunctional out;
  out.place = place_of(st, f);
  const std::size_t a = out.place.a, b = a + 1;
  const double w = out.place.w;
  const Vec3& rel = f.rel_N;
  const Layout& x = s.x;
  out.H = MatX::Zero(3, x.d());
  out.H.leftCols(x.S) = (1 - w) * s.G[a] + w * s.G[b] + cross_columns((1 - w) * s.G_omega[a] + w * s.G_omega[b], rel);
  out.H.middleCols(x.walk(), 3).setIdentity();
  // station a's amplitudes: (1 − w)(e*_a + ω_a × rel) + w e_a; station b's: w (e*_b + ω_b × rel)
  const MatX at_a = (1 - w) * (s.E_star[a] + cross_columns(s.E_omega[a], rel)) + w * s.E[a];
  if (w > 0) {
    out.step = b;
    out.H.middleCols(x.eps(), x.R) = w * (s.E_star[b] + cross_columns(s.E_omega[b], rel));
    out.H.middleCols(x.prev(), x.R) = at_a - s.E[a];  // W_a = W_b − E_a ε_a
  } else {
    out.step = a;
    out.H.middleCols(x.eps(), x.R) = at_a;
  }
  out.noise = f.rel_covariance_N + f.coil_sigma_m * f.coil_sigma_m * Mat3::Identity();
  const PathPoint p = point_at_md(st, position_N, f.md_m);
  out.z = p.position_N + rel - f.coil_N;
  return out;
}

void check_fix(const PathFix& f) {
  const std::string where = f.line ? fmt::format("fix on line {}", f.line) : std::string("fix");
  if (!f.coil_N.allFinite() || !f.rel_N.allFinite() || !f.rel_covariance_N.allFinite() || !std::isfinite(f.md_m))
    throw ArgumentError(fmt::format("{}: its positions and covariance must be finite", where));
  if (!(f.coil_sigma_m >= 0)) throw ArgumentError(fmt::format("{}: the coil's σ must be ≥ 0", where));
  if (f.rel_N.norm() > kMaxTrackingRangeM)
    throw ArgumentError(fmt::format("{}: the coil {:.4g} m from the unit lies beyond a tracker's reach ({:g} m)", where,
                                    f.rel_N.norm(), kMaxTrackingRangeM));
  const Mat3 R = f.rel_covariance_N + f.coil_sigma_m * f.coil_sigma_m * Mat3::Identity();
  Eigen::LLT<Mat3> llt(0.5 * (R + R.transpose()));
  if (llt.info() != Eigen::Success || !(R.diagonal().minCoeff() > 0))
    throw ArgumentError(fmt::format("{}: its covariance is not positive definite", where));
}

void poll(const std::atomic<bool>* stop) {
  if (stop && stop->load(std::memory_order_relaxed)) throw Interrupted();
}

void set_norm(FixResult& res, double chi2) {
  res.normalised = std::sqrt(std::max(0.0, chi2));
  res.chi2_probability = chi2_3_tail(res.normalised * res.normalised);
}

/// One smoothing pass over the stations with a given set of fixes kept.
struct Pass {
  std::vector<FixResult> fixes;    ///< kept: leave-one-out against the others; left out: against the kept
  std::vector<Vec3> shift_N;       ///< per station (when asked): E[δr_k | fixes kept] (m)
  std::vector<Mat3> reduction_N;   ///< Cov(δr_k) − Cov(δr_k | fixes kept) (m²)
};

/// What the forward pass leaves for the backward one at each fix.
struct Substep {
  MatX HP;     ///< H P⁻ (3 × d), P⁻ the state's covariance before this fix
  Vec3 Hx;     ///< H x⁻
  Mat3 prior;  ///< H P⁻ Hᵀ
  Mat3 S_inv;  ///< kept: (H P⁻ Hᵀ + R)⁻¹
  MatX K;      ///< kept: the gain P⁻ Hᵀ S⁻¹ (d × 3)
  Vec3 nu;     ///< kept: the innovation z − H x⁻
};

/// A fix's verdict from the smoothed state at its step (λ, Λ: the Bryson–Frazier adjoint there,
/// the fix itself included when kept). The smoothed H x has covariance Σ = H P⁻ Hᵀ − HP Λ PHᵀ.
/// Kept: its leave-one-out residual Q_ff⁻¹ (S⁻¹ z)_f with (S⁻¹ z)_f = R⁻¹ r, r = z − H x̂,
/// Q_ff = R⁻¹ (R − Σ) R⁻¹: the residual R D⁻¹ r, its covariance R D⁻¹ R, χ² = rᵀ D⁻¹ r with
/// D = R − Σ = R (V + R)⁻¹ R for V the fix's variance given the others. Left out: r with
/// covariance Σ + R.
FixResult verdict(const FixFunctional& f, const Substep& u, bool kept, const VecX& lambda, const MatX& Lambda) {
  const Vec3 r = f.z - (u.Hx - u.HP * lambda);
  Mat3 sigma = u.prior - u.HP * Lambda * u.HP.transpose();
  sigma = 0.5 * (sigma + sigma.transpose());
  FixResult res;
  res.used = kept;
  if (!kept) {
    res.residual_N = r;
    res.residual_covariance_N = sigma + f.noise;
    set_norm(res, r.dot(res.residual_covariance_N.ldlt().solve(r)));
    return res;
  }
  // D's eigenvalues kept above rounding (it is positive definite by construction)
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(f.noise - sigma);
  const Vec3 l = eig.eigenvalues().cwiseMax(1e-12 * f.noise.trace());
  const Mat3 D_inv = eig.eigenvectors() * l.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  res.residual_N = f.noise * (D_inv * r);
  res.residual_covariance_N = f.noise * D_inv * f.noise;
  set_norm(res, r.dot(D_inv * r));
  return res;
}

/// The fixes conditioned on, in the order they are taken in along the stations.
struct Schedule {
  const ErrorStructure& s;
  const std::vector<FixFunctional>& fx;
  std::vector<std::size_t> order;  ///< fixes by step
};

/// The forward pass's update by one fix: its prediction from the state (x, P), and where the fix
/// is kept the Kalman update x += K ν, P −= K H P with K = P Hᵀ S⁻¹, S = H P Hᵀ + R, ν = z − H x.
void condition_forward(const FixFunctional& F, bool kept, Substep& u, VecX& xs, MatX& P) {
  u.HP = F.H * P;
  u.Hx = F.H * xs;
  u.prior = u.HP * F.H.transpose();
  if (!kept) return;
  const Mat3 S = 0.5 * (u.prior + u.prior.transpose()) + F.noise;
  u.S_inv = S.llt().solve(Mat3::Identity());
  u.K = u.HP.transpose() * u.S_inv;
  u.nu = F.z - u.Hx;
  xs += u.K * u.nu;
  P -= u.K * u.HP;
  P = 0.5 * (P + P.transpose()).eval();
}

/// The backward pass's step over a kept fix (modified Bryson–Frazier):
/// λ = −Hᵀ S⁻¹ ν + Ĉᵀ λ,  Λ = Hᵀ S⁻¹ H + Ĉᵀ Λ Ĉ,  Ĉ = I − K H.
void condition_back(const FixFunctional& F, const Substep& u, VecX& lambda, MatX& Lambda) {
  lambda -= F.H.transpose() * (u.S_inv * u.nu + u.K.transpose() * lambda);
  const MatX LK = Lambda * u.K;
  const MatX HtLK = F.H.transpose() * LK.transpose();
  Lambda += F.H.transpose() * ((u.K.transpose() * LK + u.S_inv) * F.H) - HtLK - HtLK.transpose();
  Lambda = 0.5 * (Lambda + Lambda.transpose()).eval();
}

/// Kalman filter forward over the stations, the modified Bryson–Frazier smoother back (no
/// inverse of a state covariance: the state holds amplitudes of zero variance). O(n d² + m d²)
/// for n stations, m fixes and a state of d = S + 3 + 2R.
Pass smooth(const Schedule& plan, const std::vector<bool>& kept, bool stations, const std::atomic<bool>* stop) {
  const ErrorStructure& s = plan.s;
  const Layout& x = s.x;
  const Index d = x.d();
  VecX xs = VecX::Zero(d);
  MatX P = MatX::Zero(d, d);
  P.topLeftCorner(x.S, x.S).setIdentity();
  P.block(x.eps(), x.eps(), x.R, x.R).setIdentity();
  std::vector<Substep> sub(plan.order.size());
  std::vector<MatX> CP(stations ? s.n : 0);
  std::vector<Vec3> Cx(stations ? s.n : 0);
  std::vector<Mat3> CPC(stations ? s.n : 0);
  std::size_t j = 0;
  for (std::size_t k = 0; k < s.n; ++k) {
    if (k % 256 == 0) poll(stop);
    if (stations) {  // C_k = [G_k, I, E*_k, 0]
      CP[k] = s.G[k] * P.topRows(x.S) + P.middleRows(x.walk(), 3) + s.E_star[k] * P.middleRows(x.eps(), x.R);
      Cx[k] = s.G[k] * xs.head(x.S) + xs.segment<3>(x.walk()) + s.E_star[k] * xs.segment(x.eps(), x.R);
      CPC[k] = CP[k].leftCols(x.S) * s.G[k].transpose() + CP[k].middleCols<3>(x.walk()) +
               CP[k].middleCols(x.eps(), x.R) * s.E_star[k].transpose();
    }
    for (; j < plan.order.size() && plan.fx[plan.order[j]].step == k; ++j) {
      const std::size_t f = plan.order[j];
      condition_forward(plan.fx[f], kept[f], sub[j], xs, P);
    }
    if (k + 1 == s.n) break;
    carry_rows(xs, x, s.E[k]);
    carry_rows(P, x, s.E[k]);
    P.transposeInPlace();
    carry_rows(P, x, s.E[k]);
    P.block(x.eps(), x.eps(), x.R, x.R).setIdentity();
  }
  Pass out;
  out.fixes.resize(plan.fx.size());
  if (stations) out.shift_N.resize(s.n), out.reduction_N.resize(s.n);
  VecX lambda = VecX::Zero(d);
  MatX Lambda = MatX::Zero(d, d);
  for (std::size_t k = s.n; k-- > 0;) {
    if (k % 256 == 0) poll(stop);
    if (k + 1 < s.n) {
      carry_back_rows(lambda, x, s.E[k]);
      carry_back_rows(Lambda, x, s.E[k]);
      Lambda.transposeInPlace();
      carry_back_rows(Lambda, x, s.E[k]);
    }
    for (; j > 0 && plan.fx[plan.order[j - 1]].step == k; --j) {
      const std::size_t f = plan.order[j - 1];
      if (kept[f]) condition_back(plan.fx[f], sub[j - 1], lambda, Lambda);
      out.fixes[f] = verdict(plan.fx[f], sub[j - 1], kept[f], lambda, Lambda);
    }
    if (stations) {
      out.shift_N[k] = Cx[k] - CP[k] * lambda;
      // the prior C P₀ Cᵀ less the smoothed C (P⁻ − P⁻ Λ P⁻) Cᵀ
      const Mat3 prior = s.G[k] * s.G[k].transpose() + s.walk_prior[k] + s.E_star[k] * s.E_star[k].transpose();
      out.reduction_N[k] = prior - CPC[k] + CP[k] * Lambda * CP[k].transpose();
    }
  }
  return out;
}

/// Which fixes the path is conditioned on (fix_selection.hpp), each evaluation one smoothing
/// pass. Returns the last pass, with the stations.
Pass test_fixes(const Schedule& plan, const FusionOptions& o, FixSelectionSummary& summary) {
  const std::size_t m = plan.fx.size();
  const Pass alone = smooth(plan, std::vector<bool>(m, false), false, o.stop);
  FixSelectionOptions so;
  so.false_alarm = o.outlier_probability;
  const std::vector<bool> kept = select_fixes(
      alone.fixes, [&](const std::vector<bool>& k) { return smooth(plan, k, false, o.stop).fixes; }, so, summary);
  return smooth(plan, kept, true, o.stop);
}

/// The likely cause when most fixes disagree with the survey and with each other.
std::string disagreement_cause(const std::vector<PathFix>& fixes, const std::vector<FixResult>& results) {
  std::vector<double> off, rel;
  for (std::size_t f = 0; f < fixes.size(); ++f) off.push_back(results[f].residual_N.norm()), rel.push_back(fixes[f].rel_N.norm());
  std::sort(off.begin(), off.end());
  const double median = off[off.size() / 2];
  return fmt::format("they lie a median {:.3g} m from where the survey puts them: are the fixes and the path in one "
                     "frame (the path from its tie-on, the coils' positions from the same origin), the lengths in one "
                     "unit (m), and the survey's error model not too narrow?",
                     median);
}

}  // namespace

void FusionOptions::validate() const {
  if (!(outlier_probability > 0 && outlier_probability < 0.5))
    throw ArgumentError("the outlier probability of a fix must lie in (0, 0.5)");
}


FusedPath fuse_fixes(const std::vector<BoreStation>& st, const PathUncertainty& survey,
                     const std::vector<PathTermErrors>& terms, const std::vector<PathFix>& fixes,
                     const FusionOptions& options) {
  options.validate();
  const std::size_t n = st.size();
  if (n < 2 || survey.position_N.size() != n || survey.covariance_N.size() != n)
    throw ArgumentError("fuse_fixes: the survey is not of these stations");
  FusedPath out{survey.position_N, survey.covariance_N, std::vector<FixResult>(fixes.size()), 0, {}};
  if (fixes.empty()) return out;
  for (const auto& f : fixes) check_fix(f);
  const ErrorStructure s = structure_of(terms, n);
  std::vector<FixFunctional> all;
  for (const auto& f : fixes) all.push_back(fix_functional(s, st, survey.position_N, f));
  Schedule plan{s, all, std::vector<std::size_t>(all.size())};
  std::iota(plan.order.begin(), plan.order.end(), std::size_t{0});
  std::stable_sort(plan.order.begin(), plan.order.end(), [&](std::size_t a, std::size_t b) { return all[a].step < all[b].step; });

  Pass pass = test_fixes(plan, options, out.summary);
  out.fixes = std::move(pass.fixes);
  for (const auto& r : out.fixes) out.used += r.used ? 1 : 0;
  if (2 * static_cast<std::size_t>(out.used) < fixes.size() || out.used == 0)
    throw InconsistentError(fmt::format("{} of {} coil fixes disagree with the survey and with each other beyond "
                                        "their σ (χ²(3) probability below {:.2g} each); {}",
                                        fixes.size() - static_cast<std::size_t>(out.used), fixes.size(),
                                        out.summary.per_fix_probability, disagreement_cause(fixes, out.fixes)));
  for (std::size_t k = 0; k < n; ++k) {
    out.position_N[k] -= pass.shift_N[k];
    out.covariance_N[k] -= pass.reduction_N[k];
  }
  return out;
}

}  // namespace hddcal
