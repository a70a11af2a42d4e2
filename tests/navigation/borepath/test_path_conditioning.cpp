// The one conditioning engine (path_conditioning.hpp) against the textbook Gaussian
// conditioning written out over every amplitude of two bores' error terms (a dense matrix, built
// from the term errors directly: independent of the chain, its copies and its smoother).
// Two bores with a Global term shared, a systematic term each and random terms; fixes of one
// bore (a coil), between the two (ranging), one between stations, one turned with the unit's own
// attitude (no random attitude), and one whose md on B lies behind the chain (a copy).
#include "hddcal/navigation/borepath/path_conditioning.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "hddcal/core/errors.hpp"

using namespace hddcal;

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using MatX = Eigen::MatrixXd;

struct TwoBores {
  std::vector<BoreStation> st[2];
  std::vector<PathTermErrors> terms[2];
};

Vec3 draw(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return {n(rng), n(rng), n(rng)};
}

PathTermErrors term(std::mt19937& rng, const char* code, Propagation p, std::size_t n) {
  PathTermErrors t;
  t.code = code;
  t.propagation = p;
  for (std::size_t k = 0; k < n; ++k) {
    t.e.push_back(draw(rng, 0.05));
    t.e_star.push_back(draw(rng, 0.02));
    t.omega.push_back(draw(rng, 0.002));
  }
  return t;
}

TwoBores two_bores(std::mt19937& rng) {
  TwoBores b;
  for (int i = 0; i < 2; ++i) {
    const std::size_t n = i == 0 ? 12 : 9;
    for (std::size_t k = 0; k < n; ++k) b.st[i].push_back({10.0 * static_cast<double>(k), 1.5, 0.3, ""});
    b.terms[i].push_back(term(rng, "DEC", Propagation::Global, n));
    b.terms[i].push_back(term(rng, i == 0 ? "ABZ" : "ABX", Propagation::Systematic, n));
    b.terms[i].push_back(term(rng, "MSZ", Propagation::Random, n));
    if (i == 0) b.terms[i].push_back(term(rng, "AZR", Propagation::Random, n));
  }
  return b;
}

/// The amplitudes' layout of the dense reference: the global and systematic terms, then every
/// random term's amplitude at every station of each bore.
struct Dense {
  int columns = 0;
  std::vector<std::vector<int>> column[2];  // per bore, per term, per station (systematic: all the same)
};

Dense dense_layout(const TwoBores& b) {
  Dense d;
  int global = -1;
  for (int i = 0; i < 2; ++i)
    for (const PathTermErrors& t : b.terms[i]) {
      const std::size_t n = b.st[i].size();
      std::vector<int> c(n);
      if (t.propagation == Propagation::Random) {
        for (auto& x : c) x = d.columns++;
      } else {
        int col = t.propagation == Propagation::Global && global >= 0 ? global : d.columns++;
        if (t.propagation == Propagation::Global) global = col;
        for (auto& x : c) x = col;
      }
      d.column[i].push_back(c);
    }
  return d;
}

/// δr and ω of bore i at station k as rows over the amplitudes (3 × columns each).
void station_rows(const TwoBores& b, const Dense& d, int i, std::size_t k, bool random_attitude, MatX& dr, MatX& om) {
  dr = MatX::Zero(3, d.columns), om = MatX::Zero(3, d.columns);
  for (std::size_t t = 0; t < b.terms[i].size(); ++t) {
    const PathTermErrors& x = b.terms[i][t];
    const bool rnd = x.propagation == Propagation::Random;
    for (std::size_t j = 0; j < k; ++j) dr.col(d.column[i][t][j]) += x.e[j];
    dr.col(d.column[i][t][k]) += x.e_star[k];
    if (!rnd || random_attitude) om.col(d.column[i][t][k]) += x.omega[k];
  }
}

MatX cross_rows(const MatX& om, const Vec3& v) {
  MatX out(3, om.cols());
  for (int c = 0; c < om.cols(); ++c) out.col(c) = Vec3(om.col(c)).cross(v);
  return out;
}

/// A fix's functional over the amplitudes, linear between stations as the engine's is.
MatX fix_rows(const TwoBores& b, const Dense& d, const ConditioningFix& f) {
  MatX H = MatX::Zero(3, d.columns);
  for (const FixLeg& leg : f.legs) {
    const int i = static_cast<int>(leg.bore);
    const double pos = leg.md_m / 10.0;
    const auto a = static_cast<std::size_t>(std::min(std::floor(pos), static_cast<double>(b.st[i].size() - 2)));
    const double w = pos - static_cast<double>(a);
    MatX dr0, om0, dr1, om1;
    station_rows(b, d, i, a, leg.random_attitude, dr0, om0);
    station_rows(b, d, i, a + 1, leg.random_attitude, dr1, om1);
    H += leg.sign * ((1 - w) * dr0 + w * dr1) + cross_rows((1 - w) * om0 + w * om1, leg.turned_N);
  }
  return H;
}

/// The two bores with bore A grown to `n` stations (its new term errors drawn), and the bores
/// as they were before (A's first stations).
std::pair<TwoBores, TwoBores> grown_bores(std::mt19937& rng, std::size_t n) {
  TwoBores grown = two_bores(rng);
  const std::size_t n0 = grown.st[0].size();
  for (std::size_t k = n0; k < n; ++k) grown.st[0].push_back({10.0 * static_cast<double>(k), 1.5, 0.3, ""});
  for (auto& t : grown.terms[0])
    for (std::size_t k = n0; k < n; ++k) t.e.push_back(draw(rng, 0.05)), t.e_star.push_back(draw(rng, 0.02)), t.omega.push_back(draw(rng, 0.002));
  TwoBores part = grown;
  part.st[0].resize(n0);
  for (auto& t : part.terms[0]) t.e.resize(n0), t.e_star.resize(n0), t.omega.resize(n0);
  return {std::move(grown), std::move(part)};
}

std::vector<ConditionedBore> bores_of(const TwoBores& b) {
  return {{&b.st[0], &b.terms[0]}, {&b.st[1], &b.terms[1]}};
}

std::vector<ConditioningFix> fixes_of() {
  std::vector<ConditioningFix> f;
  const auto coil = [](double md) {
    ConditioningFix x;
    x.legs.push_back({0, md, 1.0, Vec3(3.0, -2.0, 8.0), true});
    x.noise_N = Vec3(1e-4, 2e-4, 3e-4).asDiagonal();
    return x;
  };
  const auto ranging = [](double md_a, double md_b, bool random_attitude) {
    ConditioningFix x;
    x.legs.push_back({0, md_a, 1.0, Vec3(-4.0, 6.0, 1.0), random_attitude});
    x.legs.push_back({1, md_b, -1.0, Vec3::Zero(), true});
    x.noise_N = Mat3::Identity() * 4e-4;
    return x;
  };
  f.push_back(coil(30.0));
  f.push_back(coil(57.5));  // between stations
  f.push_back(ranging(80.0, 60.0, true));
  f.push_back(ranging(90.0, 70.0, false));  // the unit's own attitude
  f.push_back(ranging(100.0, 40.0, true));  // B's point behind the chain: a copy
  f.push_back(ranging(110.0, 80.0, true));
  return f;
}

}  // namespace

TEST(PathConditioning, EqualsTheDenseGaussianConditioningOfTwoBores) {
  std::mt19937 rng(7);
  const TwoBores b = two_bores(rng);
  const Dense d = dense_layout(b);
  std::vector<ConditioningFix> fixes = fixes_of();
  const int m = static_cast<int>(fixes.size());
  // The fixes' functionals, and innovations drawn from their own prior (so that every fix passes).
  MatX H(3 * m, d.columns), R = MatX::Zero(3 * m, 3 * m);
  for (int f = 0; f < m; ++f) {
    H.middleRows<3>(3 * f) = fix_rows(b, d, fixes[static_cast<std::size_t>(f)]);
    R.block<3, 3>(3 * f, 3 * f) = fixes[static_cast<std::size_t>(f)].noise_N;
  }
  std::normal_distribution<double> n01;
  Eigen::VectorXd amp(d.columns), y(3 * m);
  for (int c = 0; c < d.columns; ++c) amp(c) = n01(rng);
  y = H * amp;
  for (int f = 0; f < m; ++f) {
    fixes[static_cast<std::size_t>(f)].innovation_N = y.segment<3>(3 * f) + 0.01 * Vec3(n01(rng), n01(rng), n01(rng));
    y.segment<3>(3 * f) = fixes[static_cast<std::size_t>(f)].innovation_N;
  }
  const Conditioning c = condition_on_fixes({{&b.st[0], &b.terms[0]}, {&b.st[1], &b.terms[1]}}, fixes);
  ASSERT_EQ(c.summary.used, static_cast<std::size_t>(m)) << c.summary.brief();

  const MatX S = H * H.transpose() + R;
  const Eigen::LDLT<MatX> Sldlt(S);
  const Eigen::VectorXd v = Sldlt.solve(y);
  // Every station: E[δr | y] = C Hᵀ S⁻¹ y and its covariance's reduction C Hᵀ S⁻¹ H Cᵀ (1e-9 of the prior's scale).
  for (int i = 0; i < 2; ++i)
    for (std::size_t k = 0; k < b.st[i].size(); ++k) {
      MatX C, om;
      station_rows(b, d, i, k, true, C, om);
      const MatX CH = C * H.transpose();
      EXPECT_LT((c.bores[static_cast<std::size_t>(i)].shift_N[k] - CH * v).norm(), 1e-9) << "bore " << i << " station " << k;
      EXPECT_LT((c.bores[static_cast<std::size_t>(i)].reduction_N[k] - CH * Sldlt.solve(CH.transpose())).norm(), 1e-9)
          << "bore " << i << " station " << k;
    }
  // The ends together: B's last − A's, the Global term correlating them.
  MatX CA, CB, om;
  station_rows(b, d, 0, b.st[0].size() - 1, true, CA, om);
  station_rows(b, d, 1, b.st[1].size() - 1, true, CB, om);
  const MatX D = CB - CA;
  Eigen::Matrix<double, 3, 6> sel;
  sel << -Mat3::Identity(), Mat3::Identity();
  EXPECT_LT((sel * c.end_prior_N * sel.transpose() - D * D.transpose()).norm(), 1e-12);
  EXPECT_LT((sel * c.end_reduction_N * sel.transpose() - D * H.transpose() * Sldlt.solve(H * D.transpose())).norm(), 1e-9);
  // Each fix's leave-one-out: y_f − E[y_f | the others], its χ² against its covariance.
  for (int f = 0; f < m; ++f) {
    std::vector<int> o;
    for (int g = 0; g < 3 * m; ++g)
      if (g / 3 != f) o.push_back(g);
    MatX Soo(o.size(), o.size()), Sfo(3, o.size());
    Eigen::VectorXd yo(o.size());
    for (std::size_t p = 0; p < o.size(); ++p) {
      yo(p) = y(o[p]);
      for (int r = 0; r < 3; ++r) Sfo(r, p) = S(3 * f + r, o[p]);
      for (std::size_t q = 0; q < o.size(); ++q) Soo(p, q) = S(o[p], o[q]);
    }
    const Eigen::LDLT<MatX> l(Soo);
    const Vec3 e = y.segment<3>(3 * f) - Sfo * l.solve(yo);
    const Mat3 Ce = S.block<3, 3>(3 * f, 3 * f) - Sfo * l.solve(Sfo.transpose());
    const FixResult& r = c.fixes[static_cast<std::size_t>(f)];
    EXPECT_LT((r.residual_N - e).norm(), 1e-9 * (1 + e.norm())) << "fix " << f;
    EXPECT_LT((r.residual_covariance_N - Ce).norm(), 1e-9) << "fix " << f;
    EXPECT_NEAR(r.normalised, std::sqrt(e.dot(Ce.ldlt().solve(e))), 1e-6) << "fix " << f;
  }
  // Against the surveys alone: y_f with its prior covariance S_ff.
  for (int f = 0; f < m; ++f) {
    const Vec3 yf = y.segment<3>(3 * f);
    EXPECT_NEAR(c.alone[static_cast<std::size_t>(f)].normalised,
                std::sqrt(yf.dot(S.block<3, 3>(3 * f, 3 * f).ldlt().solve(yf))), 1e-6);
  }
}

TEST(PathConditioning, RefusesALegOffItsBore) {
  std::mt19937 rng(3);
  const TwoBores b = two_bores(rng);
  ConditioningFix f;
  f.legs.push_back({1, 95.0, -1.0, Vec3::Zero(), true});  // B ends at 80 m
  EXPECT_THROW(condition_on_fixes({{&b.st[0], &b.terms[0]}, {&b.st[1], &b.terms[1]}}, {f}), ArgumentError);
  f.legs = {{2, 10.0, 1.0, Vec3::Zero(), true}};  // no third bore
  EXPECT_THROW(condition_on_fixes({{&b.st[0], &b.terms[0]}, {&b.st[1], &b.terms[1]}}, {f}), ArgumentError);
}

// Stations appended to a bore beyond every fix (extend_conditioning): from the state at the
// bore's last station, the new stations' shifts and reductions are those of conditioning the
// grown bores from scratch, and the stations it had keep theirs (the new ones say nothing of
// them). Bore A of the two (a Global term shared with B) grown from 12 to 20 stations.
TEST(PathConditioning, StationsAppendedBeyondTheFixesFollowFromTheTail) {
  std::mt19937 rng(11);
  const auto [grown, part] = grown_bores(rng, 20);
  const std::size_t n0 = part.st[0].size(), n = grown.st[0].size();
  const std::vector<ConditioningFix> fixes = fixes_of();
  const Conditioning before = condition_on_fixes(bores_of(part), fixes);
  const Conditioning whole = condition_on_fixes(bores_of(grown), fixes);
  ASSERT_EQ(before.tails.size(), 2u);
  ConditionedTail tail = before.tails[0];
  const ConditionedShift more = extend_conditioning(tail, {&grown.st[0], &grown.terms[0]}).stations;
  ASSERT_EQ(more.shift_N.size(), n - n0 + 1);  // from the tail's station on
  EXPECT_EQ(tail.station, n - 1);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& s = k + 1 < n0 ? before.bores[0].shift_N[k] : more.shift_N[k + 1 - n0];
    const Mat3& r = k + 1 < n0 ? before.bores[0].reduction_N[k] : more.reduction_N[k + 1 - n0];
    EXPECT_LT((s - whole.bores[0].shift_N[k]).norm(), 1e-10) << "station " << k;
    EXPECT_LT((r - whole.bores[0].reduction_N[k]).norm(), 1e-10) << "station " << k;
  }
  // Another model's terms are refused.
  TwoBores other = grown;
  other.terms[0].pop_back();
  ConditionedTail t2 = before.tails[0];
  EXPECT_THROW(extend_conditioning(t2, {&other.st[0], &other.terms[0]}), ArgumentError);
}

// New coil fixes taken in at the tail (a Kalman filter's step): the end of the bore is then
// conditioned on every fix exactly as the smoother of the whole conditions it, and the last
// new fix's test is its leave-one-out test of the whole (no fix after it).
TEST(PathConditioning, NewFixesAtTheTailConditionTheEndAsTheWhole) {
  std::mt19937 rng(12);
  const auto [grown, part] = grown_bores(rng, 20);  // bore A: 12 stations (md 0–110 m), then 20
  std::vector<ConditioningFix> fixes = fixes_of(), added;
  for (const double md : {110.0, 155.0, 190.0}) {  // at the tail's station, between two new ones, at the last
    ConditioningFix x;
    x.legs.push_back({0, md, 1.0, Vec3(2.0, 1.0, -6.0), true});
    x.noise_N = Vec3(2e-4, 1e-4, 3e-4).asDiagonal();
    x.innovation_N = draw(rng, 0.05);
    added.push_back(x);
  }
  ConditioningOptions keep_all;
  keep_all.false_alarm = 1e-300;
  const Conditioning before = condition_on_fixes(bores_of(part), fixes, keep_all);
  std::vector<ConditioningFix> all = fixes;
  all.insert(all.end(), added.begin(), added.end());
  const Conditioning whole = condition_on_fixes(bores_of(grown), all, keep_all);
  for (const auto& f : whole.fixes) ASSERT_TRUE(f.used);
  ConditionedTail tail = before.tails[0];
  const TailExtension more = extend_conditioning(tail, {&grown.st[0], &grown.terms[0]}, added, 1e-300);
  ASSERT_EQ(more.fixes.size(), 3u);
  for (const auto& f : more.fixes) EXPECT_TRUE(f.used);
  EXPECT_LT((more.stations.shift_N.back() - whole.bores[0].shift_N.back()).norm(), 1e-10);
  EXPECT_LT((more.stations.reduction_N.back() - whole.bores[0].reduction_N.back()).norm(), 1e-10);
  EXPECT_NEAR(more.fixes.back().normalised, whole.fixes.back().normalised, 1e-8 * whole.fixes.back().normalised);
  // The state at the end is the tail's: a station appended with no fix follows from it alike.
  // A fix behind the tail's station is refused.
  ConditionedTail t2 = before.tails[0];
  std::vector<ConditioningFix> behind{added.front()};
  behind.front().legs[0].md_m = 95.0;
  EXPECT_THROW(extend_conditioning(t2, {&grown.st[0], &grown.terms[0]}, behind, 1e-300), ArgumentError);
}
