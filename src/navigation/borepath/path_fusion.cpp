#include "hddcal/navigation/borepath/path_fusion.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <array>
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

/// The path's error model split by propagation: the systematic terms' accumulated errors per
/// station, the random terms' errors and their prefix sums.
struct ErrorStructure {
  std::vector<const PathTermErrors*> sys, rnd;
  std::vector<MatX> G;      ///< per station k: 3 × S, column i = e*_ik + Σ_{j<k} e_ij (systematic)
  std::vector<Mat3> P;      ///< P[k] = Σ_i Σ_{j<k} e_ij e_ijᵀ over the random terms (P[n]: all)
  std::size_t n = 0;
};

ErrorStructure structure_of(const std::vector<PathTermErrors>& terms, std::size_t n) {
  ErrorStructure s;
  s.n = n;
  for (const auto& t : terms) {
    if (t.e.size() != n || t.e_star.size() != n || t.omega.size() != n)
      throw ArgumentError("fuse_fixes: the term errors are not of these stations");
    (t.propagation == Propagation::Random ? s.rnd : s.sys).push_back(&t);
  }
  const auto S = static_cast<Eigen::Index>(s.sys.size());
  s.G.assign(n, MatX::Zero(3, S));
  for (Eigen::Index i = 0; i < S; ++i) {
    Vec3 sum = Vec3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      s.G[k].col(i) = sum + s.sys[static_cast<std::size_t>(i)]->e_star[k];
      sum += s.sys[static_cast<std::size_t>(i)]->e[k];
    }
  }
  s.P.assign(n + 1, Mat3::Zero());
  for (std::size_t k = 0; k < n; ++k) {
    s.P[k + 1] = s.P[k];
    for (const auto* t : s.rnd) s.P[k + 1] += t->e[k] * t->e[k].transpose();
  }
  return s;
}

/// A linear functional of the random amplitudes ε_ij (3 rows): coefficient e_ij for j < cut,
/// the explicit vectors x[e][i] at the stations idx[e], zero elsewhere.
struct RandomFunctional {
  std::size_t cut = 0;
  int explicit_count = 0;
  std::array<std::size_t, 2> idx{};
  std::array<std::vector<Vec3>, 2> x;
};

Vec3 coefficient(const RandomFunctional& f, const ErrorStructure& s, std::size_t i, std::size_t j) {
  if (j < f.cut) return s.rnd[i]->e[j];
  for (int e = 0; e < f.explicit_count; ++e)
    if (f.idx[static_cast<std::size_t>(e)] == j) return f.x[static_cast<std::size_t>(e)][i];
  return Vec3::Zero();
}

/// E[(Σ f ε)(Σ g ε)ᵀ] for unit-normal independent ε: the shared prefix from P, the rest term by
/// term at the few stations where either has an explicit coefficient.
Mat3 random_covariance(const RandomFunctional& f, const RandomFunctional& g, const ErrorStructure& s) {
  const std::size_t m = std::min({f.cut, g.cut, s.n});
  Mat3 c = s.P[m];
  std::array<std::size_t, 4> js{};
  int nj = 0;
  for (const RandomFunctional* h : {&f, &g})
    for (int e = 0; e < h->explicit_count; ++e) {
      const std::size_t j = h->idx[static_cast<std::size_t>(e)];
      if (j >= m && std::find(js.begin(), js.begin() + nj, j) == js.begin() + nj) js[static_cast<std::size_t>(nj++)] = j;
    }
  for (int q = 0; q < nj; ++q)
    for (std::size_t i = 0; i < s.rnd.size(); ++i)
      c += coefficient(f, s, i, js[static_cast<std::size_t>(q)]) * coefficient(g, s, i, js[static_cast<std::size_t>(q)]).transpose();
  return c;
}

/// Station k's position error: e_ij for j < k, e*_ik at k.
RandomFunctional station_functional(const ErrorStructure& s, std::size_t k) {
  RandomFunctional f;
  f.cut = k;
  f.explicit_count = 1;
  f.idx[0] = k;
  for (const auto* t : s.rnd) f.x[0].push_back(t->e_star[k]);
  return f;
}

/// Where a fix lies on the path: between stations a and a + 1, a fraction w of the course on.
struct FixPlace {
  std::size_t a = 0;
  double w = 0.0;
  std::size_t last() const { return w > 0 ? a + 1 : a; }
};

FixPlace place_of(const std::vector<BoreStation>& st, const PathFix& f) {
  const double md0 = st.front().md_m, md1 = st.back().md_m;
  if (!(f.md_m >= md0 - 1e-9 && f.md_m <= md1 + 1e-9)) {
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

/// A fix's measurement as functionals of the amplitudes: its systematic rows H (3 × S) and its
/// random functional; δr(md) + ω(md) × rel with both interpolated over the course.
struct FixFunctional {
  FixPlace place;
  MatX H;
  RandomFunctional r;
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
  out.H = (1 - w) * s.G[a] + w * s.G[b];
  for (std::size_t i = 0; i < s.sys.size(); ++i)
    out.H.col(static_cast<Eigen::Index>(i)) += ((1 - w) * s.sys[i]->omega[a] + w * s.sys[i]->omega[b]).cross(rel);
  out.r.cut = a;
  out.r.explicit_count = w > 0 ? 2 : 1;
  out.r.idx = {a, b};
  for (const auto* t : s.rnd) {
    out.r.x[0].push_back((1 - w) * (t->e_star[a] + t->omega[a].cross(rel)) + w * t->e[a]);
    out.r.x[1].push_back(w * (t->e_star[b] + t->omega[b].cross(rel)));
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

/// The fixes' joint covariance S = Σ_zz + R (3m × 3m).
MatX fix_covariance(const std::vector<FixFunctional>& fx, const ErrorStructure& s) {
  const auto m = static_cast<Eigen::Index>(fx.size());
  MatX S(3 * m, 3 * m);
  for (Eigen::Index f = 0; f < m; ++f)
    for (Eigen::Index g = 0; g <= f; ++g) {
      const auto& F = fx[static_cast<std::size_t>(f)];
      const auto& Gf = fx[static_cast<std::size_t>(g)];
      Mat3 c = F.H * Gf.H.transpose() + random_covariance(F.r, Gf.r, s);
      if (f == g) c += F.noise;
      S.block<3, 3>(3 * f, 3 * g) = c;
      S.block<3, 3>(3 * g, 3 * f) = c.transpose();
    }
  return S;
}

std::vector<Eigen::Index> rows_of(const std::vector<std::size_t>& fixes) {
  std::vector<Eigen::Index> r;
  for (std::size_t f : fixes)
    for (Eigen::Index c = 0; c < 3; ++c) r.push_back(3 * static_cast<Eigen::Index>(f) + c);
  return r;
}

/// The fixes kept, with S⁻¹ of their rows. S⁻¹ is computed afresh (Cholesky) at every change:
/// the rank-3 updates of the inverse lose every digit over a few changes where S spans the
/// survey's metres and the fixes' millimetres (S's condition ~1e8), and leave-one-out norms of
/// hundreds of metres result. A change is a verdict, so the cost is O(m³) per fix left out.
class FixSet {
 public:
  FixSet(const MatX& S_all, const VecX& z_all, std::vector<std::size_t> used) : S_(S_all), z_(z_all), used_(std::move(used)) {
    refresh();
  }
  /// Q = S_UU⁻¹.
  void refresh() {
    const auto r = rows_of(used_);
    Q_ = MatX::Identity(static_cast<Eigen::Index>(r.size()), static_cast<Eigen::Index>(r.size()));
    if (!r.empty()) Eigen::LLT<MatX>(S_(r, r)).solveInPlace(Q_);
  }
  const std::vector<std::size_t>& used() const { return used_; }
  bool contains(std::size_t f) const { return std::find(used_.begin(), used_.end(), f) != used_.end(); }

  /// Every kept fix's leave-one-out residual against the others: r = (Q_ff)⁻¹ (Q z)_f. Returns
  /// the position in used() of the least probable one.
  std::size_t leave_one_out(std::vector<FixResult>& out) const {
    const VecX a = Q_ * z_(rows_of(used_));
    std::size_t worst = 0;
    for (std::size_t u = 0; u < used_.size(); ++u) {
      const auto q = static_cast<Eigen::Index>(3 * u);
      const Mat3 C = Q_.block<3, 3>(q, q).inverse();
      FixResult& res = out[used_[u]];
      res.residual_N = C * a.segment<3>(q);
      res.residual_covariance_N = C;
      set_norm(res, a.segment<3>(q).dot(res.residual_N));
      if (res.chi2_probability < out[used_[worst]].chi2_probability) worst = u;
    }
    return worst;
  }

  /// A fix not kept: its residual against the kept ones, z_f − S_fU S_UU⁻¹ z_U (against the
  /// survey alone when none is kept).
  void residual_of(std::size_t f, FixResult& res) const {
    const auto r = rows_of(used_);
    const auto rf = rows_of({f});
    const MatX SfU = S_(rf, r);
    res.residual_N = z_(rf) - SfU * (Q_ * z_(r));
    res.residual_covariance_N = S_(rf, rf) - SfU * Q_ * SfU.transpose();
    set_norm(res, res.residual_N.dot(res.residual_covariance_N.ldlt().solve(res.residual_N)));
  }

  /// Leaves out the kept fix at position u.
  void remove(std::size_t u) {
    used_.erase(used_.begin() + static_cast<std::ptrdiff_t>(u));
    refresh();
  }
  /// Takes fix f back.
  void add(std::size_t f) {
    used_.push_back(f);
    refresh();
  }

  static void set_norm(FixResult& res, double chi2) {
    res.normalised = std::sqrt(std::max(0.0, chi2));
    res.chi2_probability = chi2_3_tail(res.normalised * res.normalised);
  }

 private:
  const MatX& S_;
  const VecX& z_;
  std::vector<std::size_t> used_;
  MatX Q_;
};

void poll(const std::atomic<bool>* stop) {
  if (stop && stop->load(std::memory_order_relaxed)) throw Interrupted();
}

/// Which fixes the path is conditioned on, by a rule that is consistent with itself: every fix
/// kept passes its leave-one-out test against the other kept ones and the survey, every fix left
/// out fails its test against the kept ones.
///  1. Each fix against the survey alone (z_f ~ N(0, S_ff)): one the survey's error model cannot
///     reach starts out, so that it cannot mask the good ones (with two fixes, one 3.5 m off, the
///     leave-one-out test alone cannot tell which is which).
///  2. The others: the least probable beyond the threshold left out, one at a time.
///  3. A fix left out that the kept ones now accept is taken back (the most probable first),
///     and 2–3 repeat; a fix taken back and left out again stays out.
std::vector<std::size_t> test_fixes(const MatX& S_all, const VecX& z_all, const FusionOptions& o,
                                    std::vector<FixResult>& out) {
  const std::size_t m = out.size();
  std::vector<std::size_t> start;
  for (std::size_t f = 0; f < m; ++f) {
    const auto rf = rows_of({f});
    const Mat3 C = S_all(rf, rf);
    const Vec3 z = z_all(rf);
    FixSet::set_norm(out[f], z.dot(C.ldlt().solve(z)));
    out[f].residual_N = z;
    out[f].residual_covariance_N = C;
    if (out[f].chi2_probability >= o.outlier_probability) start.push_back(f);
  }
  FixSet set(S_all, z_all, start);
  std::vector<int> returns(m, 0);
  for (std::size_t round = 0; round <= 2 * m; ++round) {
    poll(o.stop);
    // 2. leave out while the worst kept fails
    while (set.used().size() > 1) {
      const std::size_t worst = set.leave_one_out(out);
      if (out[set.used()[worst]].chi2_probability >= o.outlier_probability) break;
      set.remove(worst);
      poll(o.stop);
    }
    if (set.used().size() == 1) set.leave_one_out(out);  // against the survey alone
    // 3. the most probable fix left out, if the kept ones accept it
    std::size_t best = m;
    FixResult best_result;
    for (std::size_t f = 0; f < m; ++f) {
      if (set.contains(f)) continue;
      FixResult r;
      set.residual_of(f, r);
      out[f] = r;
      if (returns[f] < 2 && r.chi2_probability >= o.outlier_probability &&
          (best == m || r.chi2_probability > best_result.chi2_probability))
        best = f, best_result = r;
    }
    if (best == m) break;
    ++returns[best];
    set.add(best);
  }
  for (std::size_t f = 0; f < m; ++f) out[f].used = set.contains(f);
  return set.used();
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

double chi2_3_tail(double x) {
  if (!(x > 0)) return 1.0;
  return std::erfc(std::sqrt(x / 2)) + std::sqrt(2 * x / kPi) * std::exp(-x / 2);
}

FusedPath fuse_fixes(const std::vector<BoreStation>& st, const PathUncertainty& survey,
                     const std::vector<PathTermErrors>& terms, const std::vector<PathFix>& fixes,
                     const FusionOptions& options) {
  options.validate();
  const std::size_t n = st.size();
  if (n < 2 || survey.position_N.size() != n || survey.covariance_N.size() != n)
    throw ArgumentError("fuse_fixes: the survey is not of these stations");
  FusedPath out{survey.position_N, survey.covariance_N, std::vector<FixResult>(fixes.size()), 0};
  if (fixes.empty()) return out;
  for (const auto& f : fixes) check_fix(f);
  const ErrorStructure s = structure_of(terms, n);
  std::vector<FixFunctional> all;
  for (const auto& f : fixes) all.push_back(fix_functional(s, st, survey.position_N, f));
  const MatX S_all = fix_covariance(all, s);
  VecX z_all(3 * static_cast<Eigen::Index>(all.size()));
  for (std::size_t f = 0; f < all.size(); ++f) z_all.segment<3>(3 * static_cast<Eigen::Index>(f)) = all[f].z;

  std::vector<std::size_t> used = test_fixes(S_all, z_all, options, out.fixes);
  out.used = static_cast<int>(used.size());
  if (2 * used.size() < fixes.size() || used.empty())
    throw InconsistentError(fmt::format("{} of {} coil fixes disagree with the survey and with each other beyond "
                                        "their σ (χ²(3) probability below {:g}); {}",
                                        fixes.size() - used.size(), fixes.size(), options.outlier_probability,
                                        disagreement_cause(fixes, out.fixes)));
  // Order the fixes kept along the path: the stations before a fix see it through a prefix
  // sum, those after through a suffix sum.
  std::sort(used.begin(), used.end(), [&](std::size_t x, std::size_t y) {
    return all[x].place.a != all[y].place.a ? all[x].place.a < all[y].place.a : all[x].place.w < all[y].place.w;
  });
  const auto rows = rows_of(used);
  const auto m = static_cast<Eigen::Index>(used.size());
  const Eigen::LLT<MatX> llt(S_all(rows, rows));
  if (llt.info() != Eigen::Success) throw ArgumentError("fuse_fixes: the fixes' covariance is not positive definite");
  const MatX U = llt.matrixL().solve(MatX::Identity(3 * m, 3 * m));  // L⁻¹
  const VecX Uz = U * z_all(rows);
  MatX Hs(3 * m, static_cast<Eigen::Index>(s.sys.size()));
  for (Eigen::Index f = 0; f < m; ++f) Hs.middleRows<3>(3 * f) = all[used[static_cast<std::size_t>(f)]].H;
  const MatX M = U * Hs;
  // T[p] = Σ_{f<p} U_f F_f with F_f = Cov(z_f, δr_k) for any station k past the fix; V[q] = Σ_{f≥q} U_f.
  RandomFunctional past;
  past.cut = n;
  std::vector<MatX> T(static_cast<std::size_t>(m) + 1, MatX::Zero(3 * m, 3)), V(static_cast<std::size_t>(m) + 1, MatX::Zero(3 * m, 3));
  for (Eigen::Index f = 0; f < m; ++f)
    T[static_cast<std::size_t>(f) + 1] =
        T[static_cast<std::size_t>(f)] + U.middleCols<3>(3 * f) * random_covariance(all[used[static_cast<std::size_t>(f)]].r, past, s);
  for (Eigen::Index f = m - 1; f >= 0; --f)
    V[static_cast<std::size_t>(f)] = V[static_cast<std::size_t>(f) + 1] + U.middleCols<3>(3 * f);

  std::size_t p = 0, q = 0;  // fixes [0, p) lie wholly before station k, [q, m) wholly after
  for (std::size_t k = 0; k < n; ++k) {
    if (k % 256 == 0) poll(options.stop);
    while (p < used.size() && all[used[p]].place.last() < k) ++p;
    while (q < used.size() && all[used[q]].place.a <= k) ++q;
    const RandomFunctional sk = station_functional(s, k);
    Mat3 Qk = s.P[k];  // Cov(z_f, δr_k) of a fix wholly after k: e_ij up to k, e_ik against e*_ik
    for (const auto* t : s.rnd) Qk += t->e[k] * t->e_star[k].transpose();
    MatX D = M * s.G[k].transpose() + T[p] + V[q] * Qk;
    for (std::size_t f = p; f < q; ++f)
      D += U.middleCols<3>(3 * static_cast<Eigen::Index>(f)) * random_covariance(all[used[f]].r, sk, s);
    out.position_N[k] -= D.transpose() * Uz;
    out.covariance_N[k] -= D.transpose() * D;
  }
  return out;
}

}  // namespace hddcal
