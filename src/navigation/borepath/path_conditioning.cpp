#include "hddcal/navigation/borepath/path_conditioning.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <utility>

#include "hddcal/core/errors.hpp"

namespace hddcal {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;
using Index = Eigen::Index;

/// A bore's rows of the state: [W (3), ε_k (R), ε_{k−1} (R)] from `at` (a copy's rows alike).
struct Rows {
  Index at = 0, R = 0;
  Index walk() const { return at; }
  Index eps() const { return at + 3; }
  Index prev() const { return at + 3 + R; }
  Index size() const { return 3 + 2 * R; }
};

/// One bore's error model per station in the state's terms.
struct BoreBlock {
  const std::vector<BoreStation>* st = nullptr;
  std::size_t n = 0;
  Rows rows;
  std::vector<MatX> G, G_omega;          ///< 3 × S (every bore's α): column of α = e*_k + Σ_{j<k} e_j, ω_k
  std::vector<MatX> E, E_star, E_omega;  ///< 3 × R: the random terms' e_k, e*_k (m), ω_k (rad)
  std::vector<Mat3> walk_prior;          ///< Cov(W_k) = Σ_{j<k} E_j E_jᵀ (m²)
};

/// α's columns: a Global term shares the column of the same code in an earlier bore.
std::vector<std::vector<Index>> alpha_columns(const std::vector<ConditionedBore>& bores, Index& S) {
  std::map<std::string, Index> global;
  std::vector<std::vector<Index>> columns(bores.size());
  S = 0;
  for (std::size_t b = 0; b < bores.size(); ++b) {
    std::set<Index> taken;
    std::map<std::string, Index> own;
    for (const PathTermErrors& t : *bores[b].terms) {
      if (t.propagation == Propagation::Random) continue;
      const auto it = global.find(t.code);
      Index c = S;
      if (t.propagation == Propagation::Global && it != global.end() && !taken.count(it->second)) c = it->second;
      else ++S;
      if (t.propagation == Propagation::Global && !own.count(t.code)) own[t.code] = c;
      taken.insert(c);
      columns[b].push_back(c);
    }
    for (const auto& [code, c] : own) global.emplace(code, c);
  }
  return columns;
}

BoreBlock block_of(const ConditionedBore& bore, const std::vector<Index>& columns, Index S, Index at) {
  BoreBlock s;
  s.st = bore.stations;
  s.n = bore.stations->size();
  std::vector<const PathTermErrors*> sys, rnd;
  for (const auto& t : *bore.terms) {
    if (t.e.size() != s.n || t.e_star.size() != s.n || t.omega.size() != s.n)
      throw ArgumentError("condition_on_fixes: a bore's term errors are not of its stations");
    (t.propagation == Propagation::Random ? rnd : sys).push_back(&t);
  }
  s.rows = {at, static_cast<Index>(rnd.size())};
  s.G.assign(s.n, MatX::Zero(3, S));
  s.G_omega.assign(s.n, MatX::Zero(3, S));
  for (std::size_t i = 0; i < sys.size(); ++i) {
    const PathTermErrors& t = *sys[i];
    Vec3 sum = Vec3::Zero();
    for (std::size_t k = 0; k < s.n; ++k) {
      s.G[k].col(columns[i]) += sum + t.e_star[k];
      s.G_omega[k].col(columns[i]) += t.omega[k];
      sum += t.e[k];
    }
  }
  const Index R = s.rows.R;
  s.E.assign(s.n, MatX(3, R));
  s.E_star.assign(s.n, MatX(3, R));
  s.E_omega.assign(s.n, MatX(3, R));
  for (Index i = 0; i < R; ++i)
    for (std::size_t k = 0; k < s.n; ++k) {
      const PathTermErrors& t = *rnd[static_cast<std::size_t>(i)];
      s.E[k].col(i) = t.e[k];
      s.E_star[k].col(i) = t.e_star[k];
      s.E_omega[k].col(i) = t.omega[k];
    }
  s.walk_prior.assign(s.n, Mat3::Zero());
  for (std::size_t k = 1; k < s.n; ++k) s.walk_prior[k] = s.walk_prior[k - 1] + s.E[k - 1] * s.E[k - 1].transpose();
  return s;
}

/// F M: the rows of M (state × anything) carried from station k to k + 1 (E = E_k):
///   W' = W + E_k ε_k,  ε_prev' = ε_k,  ε' new (zero rows: its prior is added by the caller).
template <class M>
void carry_rows(M& m, const Rows& x, const MatX& E) {
  m.middleRows(x.walk(), 3).noalias() += E * m.middleRows(x.eps(), x.R);
  m.middleRows(x.prev(), x.R) = m.middleRows(x.eps(), x.R);
  m.middleRows(x.eps(), x.R).setZero();
}

/// M Fᵀ: the columns alike (F P Fᵀ is carry_rows then carry_cols).
template <class M>
void carry_cols(M& m, const Rows& x, const MatX& E) {
  m.middleCols(x.walk(), 3).noalias() += m.middleCols(x.eps(), x.R) * E.transpose();
  m.middleCols(x.prev(), x.R) = m.middleCols(x.eps(), x.R);
  m.middleCols(x.eps(), x.R).setZero();
}

/// Fᵀ M: the adjoint's rows carried back from station k + 1 to k (E = E_k).
template <class M>
void carry_back_rows(M& m, const Rows& x, const MatX& E) {
  m.middleRows(x.eps(), x.R).noalias() = E.transpose() * m.middleRows(x.walk(), 3);
  m.middleRows(x.eps(), x.R) += m.middleRows(x.prev(), x.R);
  m.middleRows(x.prev(), x.R).setZero();
}

/// M F: the adjoint's columns alike (Fᵀ Λ F is carry_back_rows then carry_back_cols).
template <class M>
void carry_back_cols(M& m, const Rows& x, const MatX& E) {
  m.middleCols(x.eps(), x.R).noalias() = m.middleCols(x.walk(), 3) * E;
  m.middleCols(x.eps(), x.R) += m.middleCols(x.prev(), x.R);
  m.middleCols(x.prev(), x.R).setZero();
}

/// Fᵀ M for a copy (rows `to` = rows `from`): the copy's rows added to the original's, then zero.
template <class M>
void copy_back_rows(M& m, const Rows& from, const Rows& to) {
  m.middleRows(from.at, from.size()) += m.middleRows(to.at, to.size());
  m.middleRows(to.at, to.size()).setZero();
}

/// Each column of A (3 × c) crossed with v: the move ω × v of v turned by each ω.
MatX cross_columns(const MatX& A, const Vec3& v) {
  MatX out(3, A.cols());
  for (Index c = 0; c < A.cols(); ++c) out.col(c) = Vec3(A.col(c)).cross(v);
  return out;
}

/// Where a leg lies on its bore: between stations a and a + 1, a fraction w of the course on;
/// the station at which the chain takes it in (a + 1 when w > 0: ε_a is then ε_prev).
struct Place {
  std::size_t a = 0, step = 0;
  double w = 0.0;
};

Place place_of(const std::vector<BoreStation>& st, double md) {
  if (!(md >= st.front().md_m && md <= st.back().md_m))
    throw ArgumentError(fmt::format("condition_on_fixes: md {:g} m lies outside the bore ({:g} to {:g} m)", md,
                                    st.front().md_m, st.back().md_m));
  const auto it = std::upper_bound(st.begin(), st.end(), md, [](double m, const BoreStation& s) { return m < s.md_m; });
  Place p;
  p.a = std::min<std::size_t>(static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - st.begin() - 1, 0)), st.size() - 2);
  const double course = st[p.a + 1].md_m - st[p.a].md_m;
  p.w = course > 0 ? std::clamp((md - st[p.a].md_m) / course, 0.0, 1.0) : 0.0;
  p.step = p.w > 0 ? p.a + 1 : p.a;
  return p;
}

/// A leg's part of its fix's functional H (3 × d), on the bore's rows or a copy's:
///   δr(md) = (1−w) δr_a + w δr_b,  δr_a = G_a α + W_b − E_a ε_a + E*_a ε_a,  δr_b = G_b α + W_b + E*_b ε_b
/// and the turn ω(md) × v interpolated alike (its random part only with random_attitude).
void add_leg(MatX& H, const BoreBlock& s, const Rows& x, const FixLeg& leg, const Place& p, Index S) {
  const std::size_t a = p.a, b = a + 1;
  const double w = p.w, sg = leg.sign, rt = leg.random_attitude ? 1.0 : 0.0;
  const Vec3& v = leg.turned_N;
  H.leftCols(S) += sg * ((1 - w) * s.G[a] + w * s.G[b]) + cross_columns((1 - w) * s.G_omega[a] + w * s.G_omega[b], v);
  H.middleCols<3>(x.walk()) += sg * Mat3::Identity();
  if (w > 0) {
    H.middleCols(x.eps(), x.R) += w * (sg * s.E_star[b] + rt * cross_columns(s.E_omega[b], v));
    H.middleCols(x.prev(), x.R) += (1 - w) * (sg * (s.E_star[a] - s.E[a]) + rt * cross_columns(s.E_omega[a], v));
  } else {
    H.middleCols(x.eps(), x.R) += sg * s.E_star[a] + rt * cross_columns(s.E_omega[a], v);
  }
}

/// The chain: each bore's stations taken in (Arrive) and left (Carry), the fixes, and the copies
/// of a bore's rows kept for a fix that needs a point the chain has passed.
enum class Kind : std::uint8_t { Arrive, Fix, Carry, Copy };
struct Event {
  Kind kind;
  std::uint32_t bore;   ///< Arrive, Carry, Copy: the bore
  std::uint32_t index;  ///< Arrive, Carry: the station; Fix: the fix; Copy: the copy
};

struct Plan {
  Index S = 0, d = 0;
  std::vector<BoreBlock> bores;
  std::vector<Rows> copies;
  std::vector<Event> events;
  std::vector<MatX> H;  ///< per fix, 3 × d
  const std::vector<ConditioningFix>* fixes = nullptr;
  std::vector<std::vector<Index>> columns;  ///< per bore, its systematic terms' columns of α
};

/// The order of the fixes along the chain: by their legs' stations, in leg order.
std::vector<std::size_t> fix_order(const std::vector<std::vector<Place>>& places) {
  std::vector<std::size_t> order(places.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t f, std::size_t g) {
    const auto& p = places[f];
    const auto& q = places[g];
    for (std::size_t l = 0; l < std::min(p.size(), q.size()); ++l)
      if (p[l].step != q[l].step) return p[l].step < q[l].step;
    return p.size() < q.size();
  });
  return order;
}

/// The events, the copies a fix out of the chain's order needs, and every fix's H.
void schedule(Plan& plan, const std::vector<ConditioningFix>& fixes, const std::vector<std::vector<Place>>& places) {
  const std::vector<std::size_t> order = fix_order(places);
  const std::size_t B = plan.bores.size();
  // A first walk finds the points the chain has passed when a fix needs them.
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> copy_of;
  {
    std::vector<std::size_t> at(B, 0);
    for (std::size_t f : order) {
      for (std::size_t l = 0; l < fixes[f].legs.size(); ++l) at[fixes[f].legs[l].bore] = std::max(at[fixes[f].legs[l].bore], places[f][l].step);
      for (std::size_t l = 0; l < fixes[f].legs.size(); ++l) {
        const std::size_t b = fixes[f].legs[l].bore;
        if (places[f][l].step < at[b] && !copy_of.count({b, places[f][l].step})) {
          const std::size_t c = copy_of.size();
          copy_of[{b, places[f][l].step}] = c;
        }
      }
    }
  }
  plan.copies.resize(copy_of.size());
  for (const auto& [key, c] : copy_of) {
    plan.copies[c] = {plan.d, plan.bores[key.first].rows.R};
    plan.d += plan.copies[c].size();
  }
  std::vector<std::size_t> at(B, 0);
  const auto arrive = [&](std::size_t b, std::size_t k) {
    plan.events.push_back({Kind::Arrive, static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(k)});
    const auto it = copy_of.find({b, k});
    if (it != copy_of.end()) plan.events.push_back({Kind::Copy, static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(it->second)});
  };
  const auto advance = [&](std::size_t b, std::size_t to) {
    for (; at[b] < to; ++at[b]) {
      plan.events.push_back({Kind::Carry, static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(at[b])});
      arrive(b, at[b] + 1);
    }
  };
  for (std::size_t b = 0; b < B; ++b) arrive(b, 0);
  plan.H.assign(fixes.size(), MatX());
  for (std::size_t f : order) {
    for (std::size_t l = 0; l < fixes[f].legs.size(); ++l) advance(fixes[f].legs[l].bore, std::max(at[fixes[f].legs[l].bore], places[f][l].step));
    MatX H = MatX::Zero(3, plan.d);
    for (std::size_t l = 0; l < fixes[f].legs.size(); ++l) {
      const FixLeg& leg = fixes[f].legs[l];
      const BoreBlock& s = plan.bores[leg.bore];
      const std::size_t step = places[f][l].step;
      const Rows& x = step == at[leg.bore] ? s.rows : plan.copies[copy_of.at({leg.bore, step})];
      add_leg(H, s, x, leg, places[f][l], plan.S);
    }
    plan.H[f] = std::move(H);
    plan.events.push_back({Kind::Fix, 0, static_cast<std::uint32_t>(f)});
  }
  for (std::size_t b = 0; b < B; ++b) advance(b, plan.bores[b].n - 1);
}

void poll(const std::atomic<bool>* stop) {
  if (stop && stop->load(std::memory_order_relaxed)) throw Interrupted();
}

void set_norm(FixResult& res, double chi2) {
  res.normalised = std::sqrt(std::max(0.0, chi2));
  res.chi2_probability = chi2_3_tail(res.normalised * res.normalised);
}

/// What the forward pass leaves for the backward one at each fix.
struct Substep {
  MatX HP;     ///< H P⁺ (3 × d), P⁺ the state's covariance after this fix (P⁻ where left out)
  Vec3 Hx;     ///< H x⁺
  Mat3 post;   ///< H P⁺ Hᵀ
  Mat3 S_inv;  ///< kept: (H P⁻ Hᵀ + R)⁻¹
  MatX K;      ///< kept: the gain P⁻ Hᵀ S⁻¹ (d × 3)
  Vec3 nu;     ///< kept: the innovation y − H x⁻
};

/// A fix's verdict from the smoothed state at its place in the chain, from the filter's state
/// after the fix (x⁺, P⁺) and the Bryson–Frazier adjoint of the fixes after it (λ⁺, Λ⁺):
/// H x̂ = H x⁺ − HP⁺ λ⁺ with covariance Σ = H P⁺ Hᵀ − HP⁺ Λ⁺ P⁺Hᵀ (the form after the update:
/// its terms are of the fixes' own size, where the prior's form subtracts numbers of the
/// survey's size from each other). Kept: its leave-one-out residual R D⁻¹ r, r = y − H x̂, of
/// covariance R D⁻¹ R, χ² = rᵀ D⁻¹ r with D = R − Σ = R (V + R)⁻¹ R for V the fix's variance
/// given the others. Left out: r with covariance Σ + R.
FixResult verdict(const ConditioningFix& f, const Substep& u, bool kept, const VecX& lambda, const MatX& Lambda) {
  const Vec3 r = f.innovation_N - (u.Hx - u.HP * lambda);
  Mat3 sigma = u.post - u.HP * Lambda * u.HP.transpose();
  sigma = 0.5 * (sigma + sigma.transpose());
  FixResult res;
  res.used = kept;
  if (!kept) {
    res.residual_N = r;
    res.residual_covariance_N = sigma + f.noise_N;
    set_norm(res, r.dot(res.residual_covariance_N.ldlt().solve(r)));
    return res;
  }
  // D's eigenvalues kept above rounding (it is positive definite by construction)
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(f.noise_N - sigma);
  const Vec3 l = eig.eigenvalues().cwiseMax(1e-12 * f.noise_N.trace());
  const Mat3 D_inv = eig.eigenvectors() * l.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  res.residual_N = f.noise_N * (D_inv * r);
  res.residual_covariance_N = f.noise_N * D_inv * f.noise_N;
  set_norm(res, r.dot(D_inv * r));
  return res;
}

/// The forward update by one fix: where it is kept the Kalman update x += K ν, P −= K H P with
/// K = P Hᵀ S⁻¹, S = H P Hᵀ + R, ν = y − H x; and the fix's view of the state after it, from
/// I − H K = R S⁻¹ (so that H P⁺ = R S⁻¹ H P⁻ and H P⁺ Hᵀ = R − R S⁻¹ R, without the survey's
/// size in them).
void condition_forward(const MatX& H, const ConditioningFix& F, bool kept, Substep& u, VecX& xs, MatX& P) {
  u.HP = H * P;
  u.Hx = H * xs;
  u.post = u.HP * H.transpose();
  if (!kept) return;
  const Mat3 S = 0.5 * (u.post + u.post.transpose()) + F.noise_N;
  u.S_inv = S.llt().solve(Mat3::Identity());
  u.K = u.HP.transpose() * u.S_inv;
  u.nu = F.innovation_N - u.Hx;
  xs += u.K * u.nu;
  P -= u.K * u.HP;
  P = 0.5 * (P + P.transpose()).eval();
  const Mat3 RS = F.noise_N * u.S_inv;  // I − H K
  u.Hx += u.nu - RS * u.nu;
  u.HP = RS * u.HP;
  u.post = F.noise_N - RS * F.noise_N;
  u.post = 0.5 * (u.post + u.post.transpose()).eval();
}

/// The backward step over a kept fix (modified Bryson–Frazier):
/// λ = −Hᵀ S⁻¹ ν + Ĉᵀ λ,  Λ = Hᵀ S⁻¹ H + Ĉᵀ Λ Ĉ,  Ĉ = I − K H.
void condition_back(const MatX& H, const Substep& u, VecX& lambda, MatX& Lambda) {
  lambda -= H.transpose() * (u.S_inv * u.nu + u.K.transpose() * lambda);
  const MatX LK = Lambda * u.K;
  const MatX HtLK = H.transpose() * LK.transpose();
  Lambda += H.transpose() * ((u.K.transpose() * LK + u.S_inv) * H) - HtLK - HtLK.transpose();
  Lambda = 0.5 * (Lambda + Lambda.transpose()).eval();
}

/// C_k (3 × d): station k's position error from the state, [G_k, I, E*_k] on α and the bore's rows.
MatX station_functional(const Plan& plan, const BoreBlock& s, std::size_t k) {
  MatX C = MatX::Zero(3, plan.d);
  C.leftCols(plan.S) = s.G[k];
  C.middleCols<3>(s.rows.walk()).setIdentity();
  C.middleCols(s.rows.eps(), s.rows.R) = s.E_star[k];
  return C;
}

/// The prior Cov(δr_k) = G Gᵀ + Cov(W_k) + E* E*ᵀ.
Mat3 station_prior(const BoreBlock& s, std::size_t k) {
  return s.G[k] * s.G[k].transpose() + s.walk_prior[k] + s.E_star[k] * s.E_star[k].transpose();
}

/// One pass with a given set of fixes kept.
struct Pass {
  std::vector<FixResult> fixes;
  std::vector<ConditionedShift> bores;  ///< with `stations` only
  VecX end_shift;
  MatX end_prior, end_reduction;
  std::vector<ConditionedTail> tails;  ///< with `stations` only
};

/// The forward filter over the chain; with `stations`, what each station's output needs.
struct Forward {
  std::vector<Substep> sub;                 ///< per fix
  std::vector<std::vector<MatX>> CP;        ///< per bore and station: C_k P⁻
  std::vector<std::vector<Vec3>> Cx;        ///< C_k x⁻
  std::vector<std::vector<Mat3>> CPC;       ///< C_k P⁻ C_kᵀ
  VecX x;
  MatX P;
};

Forward forward(const Plan& plan, const std::vector<bool>& kept, bool stations, const std::atomic<bool>* stop) {
  Forward fw;
  const Index d = plan.d;
  fw.x = VecX::Zero(d);
  fw.P = MatX::Zero(d, d);
  VecX& xs = fw.x;
  MatX& P = fw.P;
  P.topLeftCorner(plan.S, plan.S).setIdentity();
  for (const BoreBlock& s : plan.bores) P.block(s.rows.eps(), s.rows.eps(), s.rows.R, s.rows.R).setIdentity();
  fw.sub.resize(plan.H.size());
  if (stations)
    for (const BoreBlock& s : plan.bores) fw.CP.emplace_back(s.n), fw.Cx.emplace_back(s.n), fw.CPC.emplace_back(s.n);
  for (std::size_t e = 0; e < plan.events.size(); ++e) {
    if (e % 256 == 0) poll(stop);
    const Event& ev = plan.events[e];
    const BoreBlock& s = plan.bores[ev.bore];
    const Rows& x = s.rows;
    switch (ev.kind) {
      case Kind::Arrive:
        if (stations) {
          const std::size_t k = ev.index;
          MatX& CP = fw.CP[ev.bore][k];
          CP = s.G[k] * P.topRows(plan.S) + P.middleRows(x.walk(), 3) + s.E_star[k] * P.middleRows(x.eps(), x.R);
          fw.Cx[ev.bore][k] = s.G[k] * xs.head(plan.S) + xs.segment<3>(x.walk()) + s.E_star[k] * xs.segment(x.eps(), x.R);
          fw.CPC[ev.bore][k] = CP.leftCols(plan.S) * s.G[k].transpose() + CP.middleCols<3>(x.walk()) +
                               CP.middleCols(x.eps(), x.R) * s.E_star[k].transpose();
        }
        break;
      case Kind::Fix:
        condition_forward(plan.H[ev.index], (*plan.fixes)[ev.index], kept[ev.index], fw.sub[ev.index], xs, P);
        break;
      case Kind::Carry:
        carry_rows(xs, x, s.E[ev.index]);
        carry_rows(P, x, s.E[ev.index]);
        carry_cols(P, x, s.E[ev.index]);
        P.block(x.eps(), x.eps(), x.R, x.R).setIdentity();
        break;
      case Kind::Copy: {
        const Rows& c = plan.copies[ev.index];
        xs.segment(c.at, c.size()) = xs.segment(x.at, x.size());
        P.middleRows(c.at, c.size()) = P.middleRows(x.at, x.size());
        P.middleCols(c.at, c.size()) = P.middleCols(x.at, x.size());
        break;
      }
    }
  }
  return fw;
}

/// The bores' last stations together: E[δr | fixes] and the reduction of their joint covariance.
void ends_of(const Plan& plan, const Forward& fw, Pass& out) {
  const auto B = static_cast<Index>(plan.bores.size());
  MatX C(3 * B, plan.d), prior = MatX::Zero(3 * B, 3 * B), G(3 * B, plan.S);
  for (Index b = 0; b < B; ++b) {
    const BoreBlock& s = plan.bores[static_cast<std::size_t>(b)];
    C.middleRows<3>(3 * b) = station_functional(plan, s, s.n - 1);
    G.middleRows<3>(3 * b) = s.G[s.n - 1];
    prior.block<3, 3>(3 * b, 3 * b) = s.walk_prior[s.n - 1] + s.E_star[s.n - 1] * s.E_star[s.n - 1].transpose();
  }
  prior += G * G.transpose();
  out.end_shift = C * fw.x;
  out.end_reduction = prior - C * fw.P * C.transpose();
  out.end_prior = std::move(prior);
}

/// Each bore's state at its last station: α and the bore's rows of the filter's final state
/// (the copies' rows, of points passed, marginalised out).
void tails_of(const Plan& plan, const std::vector<ConditionedBore>& bores, const std::vector<std::vector<Index>>& columns,
              const Forward& fw, Pass& out) {
  for (std::size_t b = 0; b < plan.bores.size(); ++b) {
    const BoreBlock& s = plan.bores[b];
    ConditionedTail t;
    t.station = s.n - 1;
    for (const auto& term : *bores[b].terms) t.terms.push_back(term.code);
    t.columns = columns[b];
    t.R = s.rows.R;
    const Index S = plan.S, r = s.rows.size();
    std::vector<Index> keep(static_cast<std::size_t>(S + r));
    std::iota(keep.begin(), keep.begin() + S, Index{0});
    std::iota(keep.begin() + S, keep.end(), s.rows.at);
    t.mean = fw.x(keep);
    t.covariance = fw.P(keep, keep);
    t.sum_N = MatX::Zero(3, S);
    std::size_t i = 0;
    for (const PathTermErrors& term : *bores[b].terms) {
      if (term.propagation == Propagation::Random) continue;
      for (std::size_t k = 0; k + 1 < s.n; ++k) t.sum_N.col(t.columns[i]) += term.e[k];
      ++i;
    }
    t.walk_prior_N = s.walk_prior[s.n - 1];
    out.tails.push_back(std::move(t));
  }
}

/// Kalman filter forward along the chain, the modified Bryson–Frazier smoother back.
Pass smooth(const Plan& plan, const std::vector<bool>& kept, bool stations, const std::atomic<bool>* stop,
            const std::vector<ConditionedBore>* bores = nullptr, const std::vector<std::vector<Index>>* columns = nullptr) {
  Forward fw = forward(plan, kept, stations, stop);
  Pass out;
  out.fixes.resize(plan.H.size());
  if (stations) {
    ends_of(plan, fw, out);
    if (bores && columns) tails_of(plan, *bores, *columns, fw, out);
    for (const BoreBlock& s : plan.bores) out.bores.push_back({std::vector<Vec3>(s.n), std::vector<Mat3>(s.n)});
  }
  const Index d = plan.d;
  VecX lambda = VecX::Zero(d);
  MatX Lambda = MatX::Zero(d, d);
  for (std::size_t e = plan.events.size(); e-- > 0;) {
    if (e % 256 == 0) poll(stop);
    const Event& ev = plan.events[e];
    const BoreBlock& s = plan.bores[ev.bore];
    switch (ev.kind) {
      case Kind::Carry:
        carry_back_rows(lambda, s.rows, s.E[ev.index]);
        carry_back_rows(Lambda, s.rows, s.E[ev.index]);
        carry_back_cols(Lambda, s.rows, s.E[ev.index]);
        break;
      case Kind::Copy: {
        const Rows& c = plan.copies[ev.index];
        copy_back_rows(lambda, s.rows, c);
        copy_back_rows(Lambda, s.rows, c);
        Lambda.transposeInPlace();
        copy_back_rows(Lambda, s.rows, c);
        break;
      }
      case Kind::Fix: {
        const std::size_t f = ev.index;
        out.fixes[f] = verdict((*plan.fixes)[f], fw.sub[f], kept[f], lambda, Lambda);
        if (kept[f]) condition_back(plan.H[f], fw.sub[f], lambda, Lambda);
        break;
      }
      case Kind::Arrive:
        if (stations) {
          const std::size_t k = ev.index;
          const MatX& CP = fw.CP[ev.bore][k];
          out.bores[ev.bore].shift_N[k] = fw.Cx[ev.bore][k] - CP * lambda;
          // the prior less the smoothed C (P⁻ − P⁻ Λ P⁻) Cᵀ
          out.bores[ev.bore].reduction_N[k] = station_prior(s, k) - fw.CPC[ev.bore][k] + CP * Lambda * CP.transpose();
        }
        break;
    }
  }
  return out;
}

Plan plan_of(const std::vector<ConditionedBore>& bores, const std::vector<ConditioningFix>& fixes) {
  Plan plan;
  plan.fixes = &fixes;
  plan.columns = alpha_columns(bores, plan.S);
  const std::vector<std::vector<Index>>& columns = plan.columns;
  plan.d = plan.S;
  for (std::size_t b = 0; b < bores.size(); ++b) {
    if (!bores[b].stations || !bores[b].terms || bores[b].stations->size() < 2)
      throw ArgumentError("condition_on_fixes: a bore needs its terms and two stations or more");
    plan.bores.push_back(block_of(bores[b], columns[b], plan.S, plan.d));
    plan.d += plan.bores.back().rows.size();
  }
  std::vector<std::vector<Place>> places(fixes.size());
  for (std::size_t f = 0; f < fixes.size(); ++f) {
    if (fixes[f].legs.empty()) throw ArgumentError("condition_on_fixes: a fix without a point on a bore");
    for (const FixLeg& leg : fixes[f].legs) {
      if (leg.bore >= bores.size()) throw ArgumentError("condition_on_fixes: a fix on a bore not given");
      places[f].push_back(place_of(*bores[leg.bore].stations, leg.md_m));
    }
  }
  schedule(plan, fixes, places);
  return plan;
}

}  // namespace

void ConditioningOptions::validate() const {
  if (!(false_alarm > 0 && false_alarm < 0.5)) throw ArgumentError("the false alarm of the fixes must lie in (0, 0.5)");
}

Conditioning condition_on_fixes(const std::vector<ConditionedBore>& bores, const std::vector<ConditioningFix>& fixes,
                                const ConditioningOptions& options) {
  options.validate();
  const Plan plan = plan_of(bores, fixes);
  const std::size_t m = fixes.size();
  Conditioning out;
  out.alone = smooth(plan, std::vector<bool>(m, false), false, options.stop).fixes;
  FixSelectionOptions so;
  so.false_alarm = options.false_alarm;
  const std::vector<bool> kept =
      m == 0 ? std::vector<bool>{}
             : select_fixes(
                   out.alone, [&](const std::vector<bool>& k) { return smooth(plan, k, false, options.stop).fixes; }, so,
                   out.summary);
  Pass pass = smooth(plan, kept, true, options.stop, &bores, &plan.columns);
  out.fixes = std::move(pass.fixes);
  out.bores = std::move(pass.bores);
  out.tails = std::move(pass.tails);
  out.end_shift_N = std::move(pass.end_shift);
  out.end_reduction_N = std::move(pass.end_reduction);
  out.end_prior_N = std::move(pass.end_prior);
  return out;
}

namespace {

/// The few stations of a bore a tail's extension reads, in the BoreBlock a leg is added from.
BoreBlock stations_block(const ConditionedTail& tail, std::size_t n) {
  BoreBlock s;
  s.n = n;
  s.rows = {tail.sum_N.cols(), tail.R};
  s.G.assign(n, MatX()), s.G_omega.assign(n, MatX()), s.E.assign(n, MatX()), s.E_star.assign(n, MatX()), s.E_omega.assign(n, MatX());
  return s;
}

/// Station k's columns in `s` (G from the tail's running sum, which holds Σ_{j<k} e_j).
void fill_station(BoreBlock& s, const std::vector<const PathTermErrors*>& sys, const std::vector<const PathTermErrors*>& rnd,
                  const ConditionedTail& tail, std::size_t k) {
  const Index S = tail.sum_N.cols(), R = tail.R;
  s.G[k] = tail.sum_N;
  s.G_omega[k] = MatX::Zero(3, S);
  for (std::size_t i = 0; i < sys.size(); ++i) {
    s.G[k].col(tail.columns[i]) += sys[i]->e_star[k];
    s.G_omega[k].col(tail.columns[i]) += sys[i]->omega[k];
  }
  s.E[k] = MatX(3, R), s.E_star[k] = MatX(3, R), s.E_omega[k] = MatX(3, R);
  for (Index i = 0; i < R; ++i) {
    const PathTermErrors& t = *rnd[static_cast<std::size_t>(i)];
    s.E[k].col(i) = t.e[k], s.E_star[k].col(i) = t.e_star[k], s.E_omega[k].col(i) = t.omega[k];
  }
}

/// A new fix at the tail's state: tested by its innovation ν against S = H P Hᵀ + R, kept (the
/// Kalman update) where its χ²(3) probability ≥ `p`.
FixResult update_tail(ConditionedTail& tail, const MatX& H, const ConditioningFix& f, double p) {
  const Vec3 nu = f.innovation_N - H * tail.mean;
  const MatX HP = H * tail.covariance;
  Mat3 S = HP * H.transpose() + f.noise_N;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Mat3> llt(S);
  if (llt.info() != Eigen::Success) throw ArgumentError("extend_conditioning: a fix's covariance is not positive definite");
  FixResult r;
  r.residual_N = nu;
  r.residual_covariance_N = S;
  set_norm(r, nu.dot(llt.solve(nu)));
  r.used = r.chi2_probability >= p;
  if (!r.used) return r;
  const MatX K = llt.solve(HP).transpose();  // P Hᵀ S⁻¹
  tail.mean += K * nu;
  tail.covariance -= K * HP;
  tail.covariance = 0.5 * (tail.covariance + tail.covariance.transpose()).eval();
  return r;
}

}  // namespace

TailExtension extend_conditioning(ConditionedTail& tail, const ConditionedBore& grown,
                                  const std::vector<ConditioningFix>& fixes, double per_fix_probability) {
  if (!grown.stations || !grown.terms || grown.stations->size() <= tail.station)
    throw ArgumentError("extend_conditioning: a bore of the tail's stations and more");
  const std::vector<BoreStation>& st = *grown.stations;
  const std::size_t n = st.size();
  std::vector<const PathTermErrors*> sys, rnd;
  std::vector<std::string> codes;
  for (const auto& t : *grown.terms) {
    if (t.e.size() != n || t.e_star.size() != n || t.omega.size() != n)
      throw ArgumentError("extend_conditioning: term errors not of the bore's stations");
    codes.push_back(t.code);
    (t.propagation == Propagation::Random ? rnd : sys).push_back(&t);
  }
  if (codes != tail.terms || static_cast<Index>(rnd.size()) != tail.R || sys.size() != tail.columns.size())
    throw ArgumentError("extend_conditioning: the bore's terms are not the tail's");
  // The new fixes by where the chain takes them in.
  std::vector<std::pair<std::size_t, std::size_t>> order;  // (step, fix)
  std::vector<Place> places;
  for (std::size_t f = 0; f < fixes.size(); ++f) {
    if (fixes[f].legs.size() != 1 || fixes[f].legs[0].bore != 0)
      throw ArgumentError("extend_conditioning: a fix of one leg on the bore");
    places.push_back(place_of(st, fixes[f].legs[0].md_m));
    if (places.back().step < tail.station || (places.back().w > 0 && places.back().a < tail.station))
      throw ArgumentError("extend_conditioning: a new fix before the tail's station");
    order.emplace_back(places.back().step, f);
  }
  std::stable_sort(order.begin(), order.end());
  const Index S = tail.sum_N.cols(), R = tail.R;
  const Rows x{S, R};
  BoreBlock block = stations_block(tail, n);
  fill_station(block, sys, rnd, tail, tail.station);
  TailExtension out;
  out.fixes.resize(fixes.size());
  std::size_t next = 0;
  for (std::size_t k = tail.station; k < n; ++k) {
    if (k > tail.station) {
      // Carried from station k − 1 to k: W += E_{k−1} ε_{k−1}, ε_{k−1} the previous, ε_k new.
      const MatX& E = block.E[k - 1];
      carry_rows(tail.mean, x, E);
      carry_rows(tail.covariance, x, E);
      carry_cols(tail.covariance, x, E);
      tail.covariance.block(x.eps(), x.eps(), R, R).setIdentity();
      tail.walk_prior_N += E * E.transpose();
      for (std::size_t i = 0; i < sys.size(); ++i) tail.sum_N.col(tail.columns[i]) += sys[i]->e[k - 1];
      fill_station(block, sys, rnd, tail, k);
    }
    for (; next < order.size() && order[next].first == k; ++next) {
      const std::size_t f = order[next].second;
      MatX H = MatX::Zero(3, tail.mean.size());
      const std::size_t b = places[f].a + 1;  // at a station (w = 0) the next one's weight is nought
      if (block.G[b].size() == 0) block.G[b] = block.G_omega[b] = MatX::Zero(3, S);
      add_leg(H, block, x, fixes[f].legs[0], places[f], S);
      out.fixes[f] = update_tail(tail, H, fixes[f], per_fix_probability);
    }
    MatX C = MatX::Zero(3, tail.mean.size());
    C.leftCols(S) = block.G[k];
    C.middleCols<3>(x.walk()).setIdentity();
    C.middleCols(x.eps(), R) = block.E_star[k];
    const Mat3 prior = block.G[k] * block.G[k].transpose() + tail.walk_prior_N + block.E_star[k] * block.E_star[k].transpose();
    out.stations.shift_N.push_back(C * tail.mean);
    out.stations.reduction_N.push_back(prior - C * tail.covariance * C.transpose());
    if (k >= 1) block.G[k - 1] = MatX(), block.G_omega[k - 1] = MatX();  // no longer read
  }
  tail.station = n - 1;
  return out;
}

}  // namespace hddcal
