#include "hddcal/navigation/borepath/intersect.hpp"
#include "hddcal/navigation/borepath/fix_selection.hpp"

#include <fmt/format.h>

#include <optional>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <map>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"

namespace hddcal {
namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

/// [v]×: the cross product v × w as a matrix times w.
Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

/// One bore's linear model: its stations from the tie-on, the survey, the systematic terms'
/// cumulative errors per station, and the random terms' sums along the bore.
struct BoreModel {
  std::vector<BoreStation> st;  ///< from the tie-on (its station first where prepended)
  bool prepended = false;
  PathUncertainty survey;
  std::vector<PathTermErrors> terms;
  /// Per systematic term (index into `terms`): J[k] = e*_k + Σ_{j<k} e_j, and ω_k.
  std::vector<std::size_t> systematic;
  std::vector<std::vector<Vec3>> J;
  /// Random terms summed over the terms: P_k = Σ_{j<k} e_j e_jᵀ, Q_k = e*_k e_kᵀ, E_k = e*_k e*_kᵀ,
  /// M_k = ω_k e_kᵀ, Ms_k = ω_k e*_kᵀ, W_k = ω_k ω_kᵀ.
  std::vector<Mat3> P, Q, E, M, Ms, W;

  /// Cov of the random errors at stations i and j (Δ_i Δ_jᵀ).
  Mat3 random_cov(std::size_t i, std::size_t j) const {
    if (i == j) return P[i] + E[i];
    if (i < j) return P[i] + Q[i];
    return P[j] + Q[j].transpose();
  }
  /// Cov(Δ_j, u) for u = Σ_t ε_t,a (ω_t,a × v), the orientation error of station a turning v.
  Mat3 random_cov_turn(std::size_t j, std::size_t a, const Vec3& v) const {
    if (j < a) return Mat3::Zero();
    const Mat3& C = j == a ? Ms[a] : M[a];  // Σ ω eᵀ: E[u Δ_jᵀ] = −[v]× C
    return (-skew(v) * C).transpose();
  }
};

BoreModel bore_model(const std::vector<BoreStation>& stations, const ErrorModel& model, const SiteReference& ref,
                     PathUncertaintyOptions uo, const TieOn& tie_on, const char* what) {
  BoreModel b;
  b.st = stations_from_tie_on(stations, tie_on, what, b.prepended, ref.declination_rad);
  uo.origin_N = tie_on.position_N;
  uo.per_source = false;
  b.survey = path_uncertainty(b.st, model, ref, uo);
  b.terms = path_term_errors(b.st, model, ref, uo);
  const std::size_t n = b.st.size();
  b.P.assign(n, Mat3::Zero()), b.Q = b.P, b.E = b.P, b.M = b.P, b.Ms = b.P, b.W = b.P;
  std::vector<Mat3> prefix(n, Mat3::Zero());
  for (std::size_t t = 0; t < b.terms.size(); ++t) {
    const PathTermErrors& x = b.terms[t];
    if (x.propagation != Propagation::Random) {
      b.systematic.push_back(t);
      std::vector<Vec3> J(n);
      Vec3 sum = Vec3::Zero();
      for (std::size_t k = 0; k < n; ++k) J[k] = x.e_star[k] + sum, sum += x.e[k];
      b.J.push_back(std::move(J));
      continue;
    }
    Mat3 sum = Mat3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      b.P[k] += sum;
      b.Q[k] += x.e_star[k] * x.e[k].transpose();
      b.E[k] += x.e_star[k] * x.e_star[k].transpose();
      b.M[k] += x.omega[k] * x.e[k].transpose();
      b.Ms[k] += x.omega[k] * x.e_star[k].transpose();
      b.W[k] += x.omega[k] * x.omega[k].transpose();
      sum += x.e[k] * x.e[k].transpose();
    }
  }
  return b;
}

/// A point of a bore at an md: two neighbouring stations and the weight of the second (linear
/// in the errors; the position by minimum curvature).
struct Point {
  std::size_t k0 = 0, k1 = 0;
  double w = 0.0;
  Vec3 position_N = Vec3::Zero();
  std::size_t nearest() const { return w < 0.5 ? k0 : k1; }
};

Point point_on(const BoreModel& b, double md, const char* what, const RangingFix& f) {
  // Within the two files' rounding an md at an end is that end (kMdRoundingM).
  const std::vector<BoreStation>& st = b.st;
  if (md < st.front().md_m - kMdRoundingM || md > st.back().md_m + kMdRoundingM)
    throw ArgumentError(fmt::format("{} line {}: {} {:g} m lies outside the bore ({:g}–{:g} m)", f.source, f.line, what,
                                    md, st.front().md_m, st.back().md_m));
  md = std::clamp(md, st.front().md_m, st.back().md_m);
  Point p;
  const MdBracket m = md_bracket(st, md);
  p.k0 = m.k0, p.k1 = m.k1, p.w = m.w;
  p.position_N = point_at_md(st, b.survey.position_N, md).position_N;
  return p;
}

/// Interpolated: Σ over the two points' stations of their weights times f(k, l).
template <class F>
Mat3 between(const Point& p, const Point& q, F f) {
  const double wp[2] = {1 - p.w, p.w}, wq[2] = {1 - q.w, q.w};
  const std::size_t kp[2] = {p.k0, p.k1}, kq[2] = {q.k0, q.k1};
  Mat3 out = Mat3::Zero();
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      if (wp[i] != 0 && wq[j] != 0) out += wp[i] * wq[j] * f(kp[i], kq[j]);
  return out;
}
template <class F>
Vec3 at(const Point& p, F f) {
  return (1 - p.w) * f(p.k0) + p.w * f(p.k1);
}

/// The amplitudes shared or not: per group the systematic term of A and/or of B.
struct Group {
  int a = -1, b = -1;  ///< index into BoreModel::systematic/J, −1: none
};
std::vector<Group> amplitude_groups(const BoreModel& A, const BoreModel& B) {
  std::vector<Group> g;
  std::map<std::string, std::size_t> global;
  for (std::size_t s = 0; s < A.systematic.size(); ++s) {
    const PathTermErrors& t = A.terms[A.systematic[s]];
    if (t.propagation == Propagation::Global) global[t.code] = g.size();
    g.push_back({static_cast<int>(s), -1});
  }
  for (std::size_t s = 0; s < B.systematic.size(); ++s) {
    const PathTermErrors& t = B.terms[B.systematic[s]];
    const auto it = global.find(t.code);
    if (t.propagation == Propagation::Global && it != global.end()) g[it->second].b = static_cast<int>(s);
    else g.push_back({-1, static_cast<int>(s)});
  }
  return g;
}

struct Problem {
  const BoreModel& A;
  const BoreModel& B;
  std::vector<Group> groups;
  const std::vector<RangingFix>& fixes;
  std::vector<Point> pa, pb;  ///< per fix its point on A and on B
  double floor_m = 0.0;       ///< IntersectOptions::fix_floor_m

  /// J of group g at bore X's station k (X: 0 = A, 1 = B).
  Vec3 J(int bore, std::size_t g, std::size_t k) const {
    const int s = bore == 0 ? groups[g].a : groups[g].b;
    if (s < 0) return Vec3::Zero();
    return (bore == 0 ? A : B).J[static_cast<std::size_t>(s)][k];
  }
  /// 3 × G: every group's J at bore X's station k.
  Eigen::MatrixXd J_row(int bore, std::size_t k) const {
    Eigen::MatrixXd out(3, static_cast<Eigen::Index>(groups.size()));
    for (std::size_t g = 0; g < groups.size(); ++g) out.col(static_cast<Eigen::Index>(g)) = J(bore, g, k);
    return out;
  }
  Vec3 omega_a(std::size_t g, std::size_t k) const {
    const int s = groups[g].a;
    return s < 0 ? Vec3::Zero() : A.terms[A.systematic[static_cast<std::size_t>(s)]].omega[k];
  }
  /// Fix f's systematic functional (3 × G): J_A(a_f) − J_B(b_f) + ω_A(a_f) × z_f.
  Eigen::MatrixXd h(std::size_t f) const {
    Eigen::MatrixXd out(3, static_cast<Eigen::Index>(groups.size()));
    for (std::size_t g = 0; g < groups.size(); ++g)
      out.col(static_cast<Eigen::Index>(g)) = at(pa[f], [&](std::size_t k) { return J(0, g, k); }) -
                                              at(pb[f], [&](std::size_t k) { return J(1, g, k); }) +
                                              omega_a(g, pa[f].nearest()).cross(fixes[f].rel_N);
    return out;
  }
  /// E[Δ_A(p) u_aᵀ], interpolated over the point p, u_a the turn of fix f at its station.
  Mat3 turn_cov(const Point& p, std::size_t f) const {
    // A vector turned with the unit's own attitude at the epoch shares none of the station's
    // random attitude errors (its own noise is in its covariance).
    if (fixes[f].attitude == RangingFix::Attitude::Epoch) return Mat3::Zero();
    const std::size_t a = pa[f].nearest();
    return (1 - p.w) * A.random_cov_turn(p.k0, a, fixes[f].rel_N) + p.w * A.random_cov_turn(p.k1, a, fixes[f].rel_N);
  }
  /// Fix f's noise: the tracker's covariance, and the turn's second-order term the linear model
  /// leaves out. A's orientation error ω turns z by ω × z + ½ ω × (ω × z): the second part
  /// shortens z by |z| |ω⊥|²/2, whose mean and spread (|z| σ², √2 |z| σ² for ω⊥ normal with σ²
  /// per axis: the prior's, half the trace of Cov(ω)) enter along z as noise.
  Mat3 fix_noise(std::size_t f) const {
    const std::size_t a = pa[f].nearest();
    double var = A.W[a].trace();
    for (std::size_t g = 0; g < groups.size(); ++g) var += omega_a(g, a).squaredNorm();
    const Vec3& z = fixes[f].rel_N;
    const double shortening = z.norm() * var / 2;  // |z| σ², σ² = var / 2
    const Vec3 u = z.normalized();
    return fixes[f].rel_covariance_N + 3 * shortening * shortening * u * u.transpose() +
           floor_m * floor_m * Mat3::Identity();
  }
  /// The random terms' part of Cov(y_f, y_g).
  Mat3 random_fix_cov(std::size_t f, std::size_t g) const {
    Mat3 c = between(pa[f], pa[g], [&](std::size_t i, std::size_t j) { return A.random_cov(i, j); }) +
             between(pb[f], pb[g], [&](std::size_t i, std::size_t j) { return B.random_cov(i, j); });
    c += turn_cov(pa[f], g) + turn_cov(pa[g], f).transpose();
    if (pa[f].nearest() == pa[g].nearest() && fixes[f].attitude == RangingFix::Attitude::Station &&
        fixes[g].attitude == RangingFix::Attitude::Station)
      c += skew(fixes[f].rel_N) * A.W[pa[f].nearest()] * skew(fixes[g].rel_N).transpose();
    return c;
  }
  /// The random terms' part of Cov(Δ_X(k), y_f) at bore X's station k.
  Mat3 random_station_fix_cov(int bore, std::size_t k, std::size_t f) const {
    const Point s{k, k, 0.0, Vec3::Zero()};
    if (bore == 1) return -between(s, pb[f], [&](std::size_t i, std::size_t j) { return B.random_cov(i, j); });
    return between(s, pa[f], [&](std::size_t i, std::size_t j) { return A.random_cov(i, j); }) + turn_cov(s, f);
  }
  /// Cov(Δ_X(k), y_used) (3 × 3u) with H_used (3u × G).
  Eigen::MatrixXd station_fix_cov(int bore, std::size_t k, const std::vector<std::size_t>& used,
                                  const Eigen::MatrixXd& H) const {
    Eigen::MatrixXd c = J_row(bore, k) * H.transpose();
    for (std::size_t u = 0; u < used.size(); ++u)
      c.block<3, 3>(0, static_cast<Eigen::Index>(3 * u)) += random_station_fix_cov(bore, k, used[u]);
    return c;
  }
};

/// The fixes' innovations, functionals and covariance over `used`.
struct FixSystem {
  Eigen::MatrixXd H, S;
  Eigen::VectorXd y;
};
FixSystem fix_system(const Problem& pr, const std::vector<std::size_t>& used, const Eigen::VectorXd& y_all,
                     const Eigen::MatrixXd& H_all) {
  const auto n = static_cast<Eigen::Index>(3 * used.size());
  FixSystem s;
  s.H.resize(n, H_all.cols());
  s.y.resize(n);
  for (std::size_t u = 0; u < used.size(); ++u) {
    s.H.middleRows<3>(static_cast<Eigen::Index>(3 * u)) = H_all.middleRows<3>(static_cast<Eigen::Index>(3 * used[u]));
    s.y.segment<3>(static_cast<Eigen::Index>(3 * u)) = y_all.segment<3>(static_cast<Eigen::Index>(3 * used[u]));
  }
  s.S = s.H * s.H.transpose();
  for (std::size_t u = 0; u < used.size(); ++u)
    for (std::size_t v = 0; v < used.size(); ++v) {
      Mat3 c = pr.random_fix_cov(used[u], used[v]);
      if (u == v) c += pr.fix_noise(used[u]);
      s.S.block<3, 3>(static_cast<Eigen::Index>(3 * u), static_cast<Eigen::Index>(3 * v)) += c;
    }
  return s;
}

/// The leave-one-out verdicts of `used` (each fix against the others) and of the rest (each
/// against every used one); the worst used fix's χ² tail.
void verdicts(const Problem& pr, const std::vector<std::size_t>& used, const FixSystem& s,
              const Eigen::LLT<Eigen::MatrixXd>& llt, std::vector<FixResult>& out, const Eigen::VectorXd& y_all,
              const Eigen::MatrixXd& H_all) {
  // Only S⁻¹'s 3 × 3 diagonal blocks are needed: with S = L Lᵀ, S⁻¹ = L⁻ᵀ L⁻¹, so block f is
  // (L⁻¹)_{·,f}ᵀ (L⁻¹)_{·,f} over L⁻¹'s rows from f's down (a third of S⁻¹'s whole cost).
  const Eigen::Index n3 = s.S.rows();
  Eigen::MatrixXd Linv = Eigen::MatrixXd::Identity(n3, n3);
  llt.matrixL().solveInPlace(Linv);
  const auto inverse_block = [&](Eigen::Index r) -> Mat3 {
    const auto cols = Linv.block(r, r, n3 - r, 3);
    return cols.transpose() * cols;
  };
  const Eigen::VectorXd v = llt.solve(s.y);
  std::vector<bool> in(pr.fixes.size(), false);
  for (std::size_t u = 0; u < used.size(); ++u) {
    const auto r = static_cast<Eigen::Index>(3 * u);
    const Mat3 Sinv_ff = inverse_block(r);
    const Mat3 C = Sinv_ff.inverse();
    FixResult& f = out[used[u]];
    f.used = true;
    f.residual_N = C * v.segment<3>(r);
    f.residual_covariance_N = C;
    f.normalised = std::sqrt(std::max(0.0, f.residual_N.dot(Sinv_ff * f.residual_N)));
    f.chi2_probability = chi2_3_tail(f.normalised * f.normalised);
    in[used[u]] = true;
  }
  for (std::size_t f = 0; f < pr.fixes.size(); ++f) {
    if (in[f]) continue;
    // Cov(y_f, y_used): the systematic functionals and the random terms.
    Eigen::MatrixXd c = H_all.middleRows<3>(static_cast<Eigen::Index>(3 * f)) * s.H.transpose();
    for (std::size_t u = 0; u < used.size(); ++u) c.block<3, 3>(0, static_cast<Eigen::Index>(3 * u)) += pr.random_fix_cov(f, used[u]);
    const Mat3 Sff = H_all.middleRows<3>(static_cast<Eigen::Index>(3 * f)) *
                         H_all.middleRows<3>(static_cast<Eigen::Index>(3 * f)).transpose() +
                     pr.random_fix_cov(f, f) + pr.fix_noise(f);
    FixResult& r = out[f];
    r.used = false;
    r.residual_N = y_all.segment<3>(static_cast<Eigen::Index>(3 * f)) - c * v;
    r.residual_covariance_N = Sff - c * llt.solve(c.transpose());
    r.normalised = std::sqrt(std::max(0.0, r.residual_N.dot(r.residual_covariance_N.ldlt().solve(r.residual_N))));
    r.chi2_probability = chi2_3_tail(r.normalised * r.normalised);
  }
}

/// Every station of bore X conditioned: positions and covariances, the tie-on's dropped.
void condition_bore(const Problem& pr, int bore, const std::vector<std::size_t>& used, const FixSystem& s,
                    const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& v, BorePath& out) {
  const BoreModel& X = bore == 0 ? pr.A : pr.B;
  // Before the bore's first fix point, a station's covariance with every fix is the same random
  // part R_k = P_k + Q_k (the fixes lie beyond it): C_Δy = [J_k, ±R_k] [H, U]ᵀ with U the stacked
  // identities, so the conditioning is [J_k, ±R_k] (MᵀS⁻¹M) [J_k, ±R_k]ᵀ with M = [H, U], one
  // small product per station instead of a solve of the fixes' size.
  std::size_t first = X.st.size();
  for (std::size_t f : used) first = std::min(first, (bore == 0 ? pr.pa[f] : pr.pb[f]).k0);
  const Eigen::Index G = s.H.cols(), n3 = s.H.rows();
  Eigen::MatrixXd M(n3, G + 3);
  M.leftCols(G) = s.H;
  for (Eigen::Index r = 0; r < n3; r += 3) M.block<3, 3>(r, G) = Mat3::Identity();
  const Eigen::MatrixXd LM = llt.matrixL().solve(M);
  const Eigen::MatrixXd T = LM.transpose() * LM;
  const Eigen::VectorXd t = M.transpose() * v;
  const double sign = bore == 0 ? 1.0 : -1.0;
  FusedPath fp;
  for (std::size_t k = X.prepended ? 1 : 0; k < X.st.size(); ++k) {
    if (k < first) {
      Eigen::MatrixXd L(3, G + 3);
      L.leftCols(G) = pr.J_row(bore, k);
      L.rightCols(3) = sign * (X.P[k] + X.Q[k]);
      fp.position_N.push_back(X.survey.position_N[k] - L * t);
      fp.covariance_N.push_back(X.survey.covariance_N[k] - L * T * L.transpose());
      continue;
    }
    const Eigen::MatrixXd c = pr.station_fix_cov(bore, k, used, s.H);
    const Eigen::MatrixXd L = llt.matrixL().solve(c.transpose());
    fp.position_N.push_back(X.survey.position_N[k] - c * v);
    fp.covariance_N.push_back(X.survey.covariance_N[k] - L.transpose() * L);
  }
  fp.used = static_cast<int>(used.size());
  out.survey = X.survey;
  if (X.prepended) {
    out.survey.position_N.erase(out.survey.position_N.begin());
    out.survey.tvd_m.erase(out.survey.tvd_m.begin());
    out.survey.covariance_N.erase(out.survey.covariance_N.begin());
  }
  out.fused = std::move(fp);
}

/// What the driller needs: B's last station − A's, fused and alone, in A's frame, the steer.
Meeting meeting_of(const Problem& pr, const std::vector<std::size_t>& used, const FixSystem& s,
                   const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& v) {
  const std::size_t na = pr.A.st.size() - 1, nb = pr.B.st.size() - 1;
  Meeting m;
  const Eigen::MatrixXd c = pr.station_fix_cov(1, nb, used, s.H) - pr.station_fix_cov(0, na, used, s.H);
  Mat3 prior = pr.A.survey.covariance_N[na] + pr.B.survey.covariance_N[nb];
  for (std::size_t g = 0; g < pr.groups.size(); ++g)
    if (pr.groups[g].a >= 0 && pr.groups[g].b >= 0) {  // a global term: one error for both bores
      const Vec3 ja = pr.J(0, g, na), jb = pr.J(1, g, nb);
      prior -= ja * jb.transpose() + jb * ja.transpose();
    }
  m.b_minus_a_survey = pr.B.survey.position_N[nb] - pr.A.survey.position_N[na];
  m.covariance_survey = prior;
  m.b_minus_a = m.b_minus_a_survey - c * v;
  const Eigen::MatrixXd L = llt.matrixL().solve(c.transpose());
  m.covariance = prior - L.transpose() * L;
  m.a_md_m = pr.A.st[na].md_m, m.b_md_m = pr.B.st[nb].md_m;
  m.a_md_text = pr.A.st[na].md_text, m.b_md_text = pr.B.st[nb].md_text;
  // A's direction at its last station: ahead, right, up; the steer onto B's last station.
  const BoreStation& la = pr.A.st[na];
  const Vec3 t = bore_tangent(la.inclination_rad, la.azimuth_rad), r = bore_right(la.azimuth_rad), up = r.cross(t);
  const Vec3& d = m.b_minus_a;
  m.ahead_m = d.dot(t), m.right_m = d.dot(r), m.up_m = d.dot(up);
  const double len = d.norm();
  if (len > 0) {
    m.steer_inclination_deg = rad2deg(std::acos(std::clamp(d.z() / len, -1.0, 1.0)));
    m.steer_azimuth_deg = rad2deg(wrap_2pi(std::atan2(d.y(), d.x())));
    // The arc tangent to t at A through B turns by 2θ over |d| θ / sin θ (θ between t and d).
    const double theta = std::acos(std::clamp(t.dot(d) / len, -1.0, 1.0));
    const double arc = theta > 1e-9 ? len * theta / std::sin(theta) : len;
    m.dogleg_deg_per_30m = rad2deg(2 * theta) / arc * 30.0;
  }
  return m;
}

/// The pre-test (fix_selection.hpp's step 1): each fix against the two surveys alone, its
/// innovation y_f of covariance S_ff = H_f H_fᵀ + its random terms' + its noise. Beyond the
/// family-wise threshold over all the fixes (Šidák) a fix is gross and starts out. Most fixes gross at once is one slip, not bad fixes: refused, with the
/// shift along B's hole they agree on (an md_b mis-entered: the coil's offset behind B's bit).
std::vector<std::size_t> pre_tested(const Problem& pr, const Eigen::VectorXd& y, const Eigen::MatrixXd& H,
                                    const IntersectOptions& o, std::vector<FixResult>& out) {
  const std::size_t m = pr.fixes.size();
  std::vector<std::size_t> used;
  std::vector<double> along_b;
  for (std::size_t f = 0; f < m; ++f) {
    const auto r = static_cast<Eigen::Index>(3 * f);
    const Mat3 S = H.middleRows<3>(r) * H.middleRows<3>(r).transpose() + pr.random_fix_cov(f, f) + pr.fix_noise(f);
    FixResult& x = out[f];
    x.residual_N = y.segment<3>(r);
    x.residual_covariance_N = S;
    x.normalised = std::sqrt(std::max(0.0, x.residual_N.dot(S.ldlt().solve(x.residual_N))));
    x.chi2_probability = chi2_3_tail(x.normalised * x.normalised);
    x.used = !(x.chi2_probability < per_fix_probability(o.outlier_probability, m));
    if (x.used) used.push_back(f);
    const Vec3 t = point_at_md(pr.B.st, pr.B.survey.position_N, pr.fixes[f].md_b).tangent_N;
    along_b.push_back(x.residual_N.dot(t));
  }
  if (2 * used.size() >= m) return used;
  std::nth_element(along_b.begin(), along_b.begin() + static_cast<std::ptrdiff_t>(m / 2), along_b.end());
  const double s = along_b[m / 2];
  throw InconsistentError(fmt::format(
      "{}: {} of {} ranging fixes lie beyond the two surveys' σ (the worst {:.1f}σ), a median {:.2f} m along B's hole "
      "from where the surveys put B's coil: md_b {:.2f} m too {} (the coil's offset behind B's bit)? both tie-ons in "
      "one frame?",
      pr.fixes.front().source, m - used.size(), m,
      std::max_element(out.begin(), out.end(), [](const FixResult& a, const FixResult& b) { return a.normalised < b.normalised; })
          ->normalised,
      s, std::abs(s), s < 0 ? "large" : "small"));
}

}  // namespace

void IntersectOptions::validate() const {
  for (const TieOn* t : {&tie_on_a, &tie_on_b})
    if (!t->position_N.allFinite() || !std::isfinite(t->station.md_m) || !std::isfinite(t->station.azimuth_rad) ||
        !(t->station.inclination_rad >= 0 && t->station.inclination_rad <= kPi))
      throw ArgumentError("intersect: a tie-on must be finite, its inclination within 0…180°");
  if (!(fix_floor_m >= 0 && fix_floor_m < 1)) throw ArgumentError("intersect: the fixes' floor lies in [0, 1) m");
  if (!(outlier_probability > 0 && outlier_probability < 0.5))
    throw ArgumentError("intersect: the outlier probability lies in (0, 0.5)");
}

}  // namespace hddcal

namespace hddcal {

namespace {
/// Each fix checked and placed on both bores (pr.pa, pr.pb), its innovation y_f (the vector less
/// the surveys' B − A) and its functional of the systematic amplitudes H_f.
void place_fixes(Problem& pr, Eigen::VectorXd& y, Eigen::MatrixXd& H) {
  const std::vector<RangingFix>& fixes = pr.fixes;
  const auto m = static_cast<Eigen::Index>(fixes.size());
  y.resize(3 * m);
  H.resize(3 * m, static_cast<Eigen::Index>(pr.groups.size()));
  for (const RangingFix& x : fixes) {
    if (!x.rel_N.allFinite() || Eigen::LLT<Mat3>(x.rel_covariance_N).info() != Eigen::Success)
      throw ArgumentError(fmt::format("{} line {}: the fix's covariance is not positive definite", x.source, x.line));
    if (x.rel_N.norm() > kMaxTrackingRangeM)
      throw ArgumentError(fmt::format("{} line {}: B's coil {:.4g} m from A's unit lies beyond a tracker's reach ({:g} m)",
                                      x.source, x.line, x.rel_N.norm(), kMaxTrackingRangeM));
    pr.pa.push_back(point_on(pr.A, x.md_a, "md_a", x));
    pr.pb.push_back(point_on(pr.B, x.md_b, "md_b", x));
  }
  for (std::size_t f = 0; f < fixes.size(); ++f) {
    const auto r = static_cast<Eigen::Index>(3 * f);
    y.segment<3>(r) = fixes[f].rel_N - (pr.pb[f].position_N - pr.pa[f].position_N);
    H.middleRows<3>(r) = pr.h(f);
  }
}
}  // namespace

Intersection intersect_bores(const std::vector<BoreStation>& stations_a, const ErrorModel& model_a,
                             const std::vector<BoreStation>& stations_b, const ErrorModel& model_b,
                             const SiteReference& reference, const IntersectOptions& options,
                             const std::vector<RangingFix>& fixes) {
  options.validate();
  if (stations_a.size() < 2 || stations_b.size() < 2) throw ArgumentError("intersect: each bore needs two stations or more");
  if (fixes.empty()) throw ArgumentError("intersect: no ranging fix");
  const BoreModel A = bore_model(stations_a, model_a, reference, options.uncertainty_a, options.tie_on_a, "bore A's tie-on");
  const BoreModel B = bore_model(stations_b, model_b, reference, options.uncertainty_b, options.tie_on_b, "bore B's tie-on");
  Problem pr{A, B, amplitude_groups(A, B), fixes, {}, {}, options.fix_floor_m};
  Eigen::VectorXd y;
  Eigen::MatrixXd H;
  place_fixes(pr, y, H);
  Intersection out;
  out.fixes.assign(fixes.size(), FixResult{});
  // The one outlier policy (fix_selection.hpp), from the pre-test against the surveys alone.
  pre_tested(pr, y, H, options, out.fixes);
  const auto used_of = [](const std::vector<bool>& kept) {
    std::vector<std::size_t> used;
    for (std::size_t f = 0; f < kept.size(); ++f)
      if (kept[f]) used.push_back(f);
    return used;
  };
  // The last evaluation's system is kept: the selection's last pass is of the fixes it keeps.
  std::vector<std::size_t> last_used;
  std::optional<FixSystem> last_system;
  std::optional<Eigen::LLT<Eigen::MatrixXd>> last_llt;
  std::vector<FixResult> last_verdicts;
  const auto system_of = [&](const std::vector<std::size_t>& used) {
    if (last_system && used == last_used) return;
    last_used = used;
    last_system = fix_system(pr, used, y, H);
    last_llt.emplace(last_system->S);
    if (last_llt->info() != Eigen::Success) throw SolverError("intersect: the fixes' covariance is not positive definite");
    last_verdicts = out.fixes;
    verdicts(pr, used, *last_system, *last_llt, last_verdicts, y, H);
  };
  const auto evaluate = [&](const std::vector<bool>& kept) {
    const std::vector<std::size_t> used = used_of(kept);
    if (used.empty()) return out.fixes;
    system_of(used);
    return last_verdicts;
  };
  FixSelectionOptions so;
  so.false_alarm = options.outlier_probability;
  const std::vector<std::size_t> used = used_of(select_fixes(out.fixes, evaluate, so, out.summary));
  if (used.empty() || 2 * used.size() < fixes.size()) {
    std::vector<double> off;
    for (std::size_t f = 0; f < fixes.size(); ++f) off.push_back(y.segment<3>(static_cast<Eigen::Index>(3 * f)).norm());
    std::nth_element(off.begin(), off.begin() + static_cast<std::ptrdiff_t>(off.size() / 2), off.end());
    throw InconsistentError(fmt::format(
        "{}: {} of {} ranging fixes disagree with the two surveys and with each other beyond their σ; they lie a "
        "median {:.3g} m from where the surveys put them: are both tie-ons in one frame, the md of each bore its own?",
        fixes.front().source, fixes.size() - used.size(), fixes.size(), off[off.size() / 2]));
  }
  system_of(used);
  out.fixes = last_verdicts;
  const FixSystem& s = *last_system;
  const Eigen::LLT<Eigen::MatrixXd>& llt = *last_llt;
  const Eigen::VectorXd v = llt.solve(s.y);
  condition_bore(pr, 0, used, s, llt, v, out.a);
  condition_bore(pr, 1, used, s, llt, v, out.b);
  out.meeting = meeting_of(pr, used, s, llt, v);
  out.meeting.a_end_N = out.a.position_N().back();
  out.meeting.b_end_N = out.b.position_N().back();
  out.used = static_cast<int>(used.size());
  return out;
}

}  // namespace hddcal
