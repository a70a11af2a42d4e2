// Path fusion (fusion.md): a bore path conditioned on coil fixes.
// - The closed form with its prefix sums against the textbook Gaussian conditioning written out
//   over every amplitude of the error model (a dense matrix; independent of the fast path).
// - Monte Carlo over simulated 1 km crossings surveyed with a declination error, an axial
//   interference, an inclination bias, station noise and a depth scale, a surface coil every
//   150 m located by the tracker: the fused error and the coverage of its 95 % ellipse.
// - A fix 3.5 m off is named and left out, and the path hardly moves.
#include "hddcal/navigation/borepath/path_fusion.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <random>
#include <string>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/simulation/crossing_simulation.hpp"

using namespace hddcal;

namespace {

struct Fused {
  SimulatedCrossing sim;
  BorePath path;
};

Fused fused_crossing(const CrossingSpec& spec, const std::vector<PathFix>* fixes = nullptr) {
  Fused f{simulate_crossing(spec), {}};
  const ErrorModel model = parse_error_model(f.sim.model_csv, "<crossing model>");
  BorePathOptions o;
  o.uncertainty = options_for(model);
  o.tie_on = f.sim.tie_on;
  f.path = compute_bore_path(f.sim.stations, model, f.sim.reference, o, {}, fixes ? *fixes : f.sim.fixes);
  return f;
}

double horizontal_error(const Eigen::Vector3d& p, const Eigen::Vector3d& truth) { return (p - truth).head<2>().norm(); }

bool inside_95(const Eigen::Vector3d& p, const Eigen::Matrix3d& C, const Eigen::Vector3d& truth) {
  const Eigen::Vector2d d = (p - truth).head<2>();
  return d.dot(C.topLeftCorner<2, 2>().inverse() * d) <= 5.991464547107979;  // χ²₂(0.95)
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// Every amplitude of the model as one column: per station the 3 × N matrix of its position
/// error, and a fix's 3 × N measurement at station k with relative vector rel (w = 0).
struct DenseModel {
  std::vector<Eigen::MatrixXd> station;  // 3 × N per station
  std::vector<Eigen::MatrixXd> omega;    // 3 × N per station: the orientation's rotation
};

DenseModel dense(const std::vector<PathTermErrors>& terms, std::size_t n) {
  std::size_t N = 0;
  for (const auto& t : terms) N += t.propagation == Propagation::Random ? n : 1;
  DenseModel d{std::vector<Eigen::MatrixXd>(n, Eigen::MatrixXd::Zero(3, static_cast<Eigen::Index>(N))),
               std::vector<Eigen::MatrixXd>(n, Eigen::MatrixXd::Zero(3, static_cast<Eigen::Index>(N)))};
  Eigen::Index col = 0;
  for (const auto& t : terms) {
    for (std::size_t k = 0; k < n; ++k) {
      if (t.propagation == Propagation::Random) {
        for (std::size_t j = 0; j < k; ++j) d.station[k].col(col + static_cast<Eigen::Index>(j)) = t.e[j];
        d.station[k].col(col + static_cast<Eigen::Index>(k)) = t.e_star[k];
        d.omega[k].col(col + static_cast<Eigen::Index>(k)) = t.omega[k];
      } else {
        Eigen::Vector3d sum = t.e_star[k];
        for (std::size_t j = 0; j < k; ++j) sum += t.e[j];
        d.station[k].col(col) = sum;
        d.omega[k].col(col) = t.omega[k];
      }
    }
    col += t.propagation == Propagation::Random ? static_cast<Eigen::Index>(n) : 1;
  }
  return d;
}

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

}  // namespace

// Against the dense conditioning: x ~ N(0, I) over every amplitude, δr_k = A_k x, a fix at
// station a and fraction w of the course to a + 1 measures ((1−w) A_a + w A_b) x + ω × rel with
// ω = ((1−w) Ω_a + w Ω_b) x, plus its noise; the posterior mean and covariance of each δr_k are
// those of the Gaussian conditional (to 1e-9 of the prior's scale). Fixes at a station, between
// two, and at the last station.
TEST(PathFusion, EqualsTheDenseGaussianConditioning) {
  CrossingSpec spec;
  spec.bore.length_m = 300;
  spec.bore.spacing_m = 20;
  spec.coil_spacing_m = 0;
  const SimulatedCrossing sim = simulate_crossing(spec);
  const ErrorModel model = parse_error_model(sim.model_csv, "<crossing model>");
  const PathUncertaintyOptions uo = options_for(model);
  const std::vector<BoreStation>& st = sim.stations;
  const PathUncertainty u = path_uncertainty(st, model, sim.reference, uo);
  const std::vector<PathTermErrors> terms = path_term_errors(st, model, sim.reference, uo);
  const std::size_t n = st.size();
  std::vector<PathFix> fixes;
  for (const auto& [k, w] : std::vector<std::pair<std::size_t, double>>{{3, 0.0}, {7, 0.4}, {n - 2, 1.0}}) {
    PathFix f;
    f.md_m = st[k].md_m + w * (st[k + 1].md_m - st[k].md_m);
    f.rel_N = Eigen::Vector3d(2.0, -3.0, -12.0);
    // z = p(md) + rel − c: a few cm, within the fix's σ
    f.coil_N = point_at_md(st, u.position_N, f.md_m).position_N + f.rel_N - Eigen::Vector3d(0.05, -0.05, 0.02);
    f.rel_covariance_N = Eigen::Vector3d(0.01, 0.02, 0.04).asDiagonal();
    f.rel_covariance_N(0, 1) = f.rel_covariance_N(1, 0) = 0.004;
    f.coil_sigma_m = 0.03;
    fixes.push_back(f);
  }
  FusionOptions fo;
  fo.outlier_probability = 1e-300;  // keep all three
  const FusedPath fused = fuse_fixes(st, u, terms, fixes, fo);
  ASSERT_EQ(fused.used, 3);

  const DenseModel d = dense(terms, n);
  const auto N = d.station[0].cols();
  Eigen::MatrixXd H(9, N);
  Eigen::VectorXd z(9);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(9, 9);
  for (std::size_t f = 0; f < 3; ++f) {
    const auto it = std::upper_bound(st.begin(), st.end(), fixes[f].md_m, [](double m, const BoreStation& s) { return m < s.md_m; });
    const std::size_t a = std::min<std::size_t>(static_cast<std::size_t>(it - st.begin()) - 1, n - 2);
    const double w = (fixes[f].md_m - st[a].md_m) / (st[a + 1].md_m - st[a].md_m);
    const Eigen::MatrixXd Om = (1 - w) * d.omega[a] + w * d.omega[a + 1];
    H.middleRows<3>(3 * static_cast<Eigen::Index>(f)) =
        (1 - w) * d.station[a] + w * d.station[a + 1] - cross_matrix(fixes[f].rel_N) * Om;
    const PathPoint p = point_at_md(st, u.position_N, fixes[f].md_m);
    z.segment<3>(3 * static_cast<Eigen::Index>(f)) = p.position_N + fixes[f].rel_N - fixes[f].coil_N;
    R.block<3, 3>(3 * static_cast<Eigen::Index>(f), 3 * static_cast<Eigen::Index>(f)) =
        fixes[f].rel_covariance_N + fixes[f].coil_sigma_m * fixes[f].coil_sigma_m * Eigen::Matrix3d::Identity();
  }
  const Eigen::MatrixXd S = H * H.transpose() + R;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::MatrixXd Ckz = d.station[k] * H.transpose();
    const Eigen::Vector3d mean = Ckz * ldlt.solve(z);
    const Eigen::Matrix3d prior = d.station[k] * d.station[k].transpose();
    const Eigen::Matrix3d post = prior - Ckz * ldlt.solve(Ckz.transpose());
    const double scale = std::max(1e-6, prior.norm());
    EXPECT_NEAR((prior - u.covariance_N[k]).norm(), 0.0, 1e-9 * scale) << "k " << k;
    EXPECT_NEAR((u.position_N[k] - mean - fused.position_N[k]).norm(), 0.0, 1e-9 * std::sqrt(scale)) << "k " << k;
    EXPECT_NEAR((post - fused.covariance_N[k]).norm(), 0.0, 1e-9 * scale) << "k " << k;
  }
  // Each fix's leave-one-out residual z_f − S_fo S_oo⁻¹ z_o and its covariance
  // S_ff − S_fo S_oo⁻¹ S_of, the Schur complement of the other two fixes' rows.
  for (Eigen::Index f = 0; f < 3; ++f) {
    std::vector<Eigen::Index> o;
    for (Eigen::Index g = 0; g < 9; ++g)
      if (g / 3 != f) o.push_back(g);
    const std::vector<Eigen::Index> r{3 * f, 3 * f + 1, 3 * f + 2};
    const Eigen::LDLT<Eigen::MatrixXd> others(S(o, o));
    const Eigen::Vector3d res = z(r) - S(r, o) * others.solve(z(o));
    const Eigen::Matrix3d C = S(r, r) - S(r, o) * others.solve(S(o, r));
    const FixResult& got = fused.fixes[static_cast<std::size_t>(f)];
    EXPECT_NEAR((got.residual_N - res).norm(), 0.0, 1e-7) << "fix " << f;
    EXPECT_NEAR((got.residual_covariance_N - C).norm(), 0.0, 1e-7 * C.norm()) << "fix " << f;
    EXPECT_NEAR(got.normalised, std::sqrt(res.dot(C.ldlt().solve(res))), 1e-6) << "fix " << f;
  }
}

// The fusion's criteria over 40 simulated 1 km crossings (seeded; heading, declination and the
// errors drawn per crossing), a surface coil 3 m beside the bore every 150 m: over every
// station the fused horizontal error has median ≤ 0.10 m and 95th percentile ≤ 0.30 m, and the
// 95 % ellipse holds 85–99.5 % of the stations (binomial spread of ~4000 correlated stations:
// a few %). The survey alone is printed for comparison.
TEST(PathFusion, MonteCarloOnCrossings) {
  std::vector<double> err_fused, err_survey;
  int inside = 0, inside_survey = 0, total = 0, rejected = 0;
  for (std::uint64_t run = 0; run < 40; ++run) {
    CrossingSpec spec;
    spec.bore.seed = 100 + run;
    spec.bore.heading_deg = 9.0 * static_cast<double>(run);
    spec.bore.declination_deg = -10.0 + 0.5 * static_cast<double>(run);
    const Fused f = fused_crossing(spec);
    for (std::size_t k = 0; k < f.sim.stations.size(); ++k) {
      const Eigen::Vector3d& t = f.sim.truth_N[k];
      err_fused.push_back(horizontal_error(f.path.fused->position_N[k], t));
      err_survey.push_back(horizontal_error(f.path.survey.position_N[k], t));
      inside += inside_95(f.path.fused->position_N[k], f.path.fused->covariance_N[k], t);
      inside_survey += inside_95(f.path.survey.position_N[k], f.path.survey.covariance_N[k], t);
      ++total;
    }
    rejected += static_cast<int>(f.sim.fixes.size()) - f.path.fused->used;
  }
  const double cover = 100.0 * inside / total;
  std::printf("survey only: median %.3f m, p95 %.3f m, 95 %% ellipse holds %.1f %%\n", quantile(err_survey, 0.5),
              quantile(err_survey, 0.95), 100.0 * inside_survey / total);
  std::printf("fused:       median %.3f m, p95 %.3f m, 95 %% ellipse holds %.1f %%; %d fixes rejected\n",
              quantile(err_fused, 0.5), quantile(err_fused, 0.95), cover, rejected);
  EXPECT_LE(quantile(err_fused, 0.5), 0.10);
  EXPECT_LE(quantile(err_fused, 0.95), 0.30);
  EXPECT_GE(cover, 85.0);
  EXPECT_LE(cover, 99.5);
}

// A fix 3.5 m off (its coil surveyed 3.5 m east of where it lies): named (left out, with a
// normalised residual far beyond 4), and the path differs from the path fused without that
// fix by no more than 0.1 m median over the stations (it is the same path: the fix is out).
TEST(PathFusion, NamesAFixThatDisagrees) {
  for (std::uint64_t run = 0; run < 5; ++run) {
    CrossingSpec spec;
    spec.bore.seed = 700 + run;
    spec.bore.heading_deg = 40.0 + 60 * static_cast<double>(run);
    const SimulatedCrossing sim = simulate_crossing(spec);
    std::vector<PathFix> bad = sim.fixes;
    const std::size_t which = 2 + run % 3;
    bad[which].coil_N += Eigen::Vector3d(0.0, 3.5, 0.0);
    const Fused with_bad = fused_crossing(spec, &bad);
    const Fused clean = fused_crossing(spec);
    const FusedPath& fb = *with_bad.path.fused;
    EXPECT_FALSE(fb.fixes[which].used) << "run " << run;
    EXPECT_GT(fb.fixes[which].normalised, 4.03) << "run " << run;
    for (std::size_t f = 0; f < fb.fixes.size(); ++f)
      if (f != which) {
        EXPECT_TRUE(fb.fixes[f].used) << "run " << run << " fix " << f;
      }
    std::vector<double> moved;
    for (std::size_t k = 0; k < sim.stations.size(); ++k)
      moved.push_back((fb.position_N[k] - clean.path.fused->position_N[k]).norm());
    EXPECT_LE(quantile(moved, 0.5), 0.1) << "run " << run;
  }
}

// A fix beyond the path's last station, or with a covariance that is not one, is refused.
TEST(PathFusion, RefusesAFixOffThePath) {
  CrossingSpec spec;
  spec.bore.length_m = 300;
  const SimulatedCrossing sim = simulate_crossing(spec);
  ASSERT_FALSE(sim.fixes.empty());
  std::vector<PathFix> fixes = sim.fixes;
  fixes[0].md_m = sim.stations.back().md_m + 10;
  EXPECT_THROW(fused_crossing(spec, &fixes), ArgumentError);
  fixes = sim.fixes;
  fixes[0].rel_covariance_N(0, 0) = -1;
  EXPECT_THROW(fused_crossing(spec, &fixes), ArgumentError);
}

// The χ²(3) tail against its tabulated values (Abramowitz & Stegun 26.4: 7.815 at 0.05,
// 11.345 at 0.01, 16.266 at 0.001).
TEST(PathFusion, ChiSquareTail) {
  EXPECT_NEAR(chi2_3_tail(7.815), 0.05, 5e-5);
  EXPECT_NEAR(chi2_3_tail(11.345), 0.01, 1e-5);
  EXPECT_NEAR(chi2_3_tail(16.266), 0.001, 1e-6);
  EXPECT_EQ(chi2_3_tail(0.0), 1.0);
}

// The fused error against the spacing of the coils (the fusion's design note): 20 crossings per spacing;
// at every spacing the fused path is better than the survey's by the median and its 95 %
// ellipse holds 85–99.5 % of the stations.
TEST(PathFusion, ErrorAgainstTheCoilSpacing) {
  for (double spacing : {75.0, 150.0, 300.0, 500.0}) {
    std::vector<double> fused, survey;
    int inside = 0;
    for (std::uint64_t run = 0; run < 20; ++run) {
      CrossingSpec spec;
      spec.bore.seed = 2000 + run;
      spec.bore.heading_deg = 17.0 * static_cast<double>(run);
      spec.coil_spacing_m = spacing;
      const Fused f = fused_crossing(spec);
      for (std::size_t k = 0; k < f.sim.stations.size(); ++k) {
        fused.push_back(horizontal_error(f.path.fused->position_N[k], f.sim.truth_N[k]));
        survey.push_back(horizontal_error(f.path.survey.position_N[k], f.sim.truth_N[k]));
        inside += inside_95(f.path.fused->position_N[k], f.path.fused->covariance_N[k], f.sim.truth_N[k]);
      }
    }
    const double cover = 100.0 * inside / static_cast<double>(fused.size());
    std::printf("coil every %3.0f m: horizontal error median %.3f m (survey %.3f), p95 %.3f m (survey %.3f), "
                "95 %% ellipse holds %.1f %%\n",
                spacing, quantile(fused, 0.5), quantile(survey, 0.5), quantile(fused, 0.95), quantile(survey, 0.95), cover);
    EXPECT_LT(quantile(fused, 0.5), quantile(survey, 0.5));
    EXPECT_GE(cover, 85.0);
    EXPECT_LE(cover, 99.5);
  }
}

namespace {

/// Every fix kept passes its leave-one-out test and every fix left out fails against the kept
/// ones: the rule the verdicts must follow whatever the order they were found in.
void expect_consistent(const FusedPath& f, double p_min, const std::string& what) {
  for (std::size_t i = 0; i < f.fixes.size(); ++i) {
    if (f.fixes[i].used) EXPECT_GE(f.fixes[i].chi2_probability, p_min) << what << " fix " << i;
    else EXPECT_LT(f.fixes[i].chi2_probability, p_min) << what << " fix " << i;
  }
}

}  // namespace

// Two fixes, one of them 3.5 m off: the leave-one-out test alone cannot tell which is which
// (each is the other's only company), the survey's own prediction can: the bad one is left
// out, the good one kept.
TEST(PathFusion, OfTwoFixesTheOneTheSurveyCannotReachIsLeftOut) {
  for (std::uint64_t run = 0; run < 5; ++run) {
    CrossingSpec spec;
    spec.bore.seed = 800 + run;
    spec.bore.heading_deg = 70.0 * static_cast<double>(run);
    spec.bore.length_m = 400;
    spec.coil_spacing_m = 150;
    const SimulatedCrossing sim = simulate_crossing(spec);
    ASSERT_GE(sim.fixes.size(), 2u);
    std::vector<PathFix> two{sim.fixes[0], sim.fixes[1]};
    const std::size_t bad = run % 2;
    two[bad].coil_N += Eigen::Vector3d(0.0, 3.5, 0.0);
    const FusedPath f = *fused_crossing(spec, &two).path.fused;
    EXPECT_FALSE(f.fixes[bad].used) << "run " << run;
    EXPECT_TRUE(f.fixes[1 - bad].used) << "run " << run;
    expect_consistent(f, 1e-3, "run " + std::to_string(run));
  }
}

// A typo in one coil's east coordinate (10 m) leaves that fix out and no other: no good fix
// whose leave-one-out probability is above the threshold stays out.
TEST(PathFusion, OneTypoLeavesOnlyItsFixOut) {
  for (std::uint64_t run = 0; run < 8; ++run) {
    CrossingSpec spec;
    spec.bore.seed = 900 + run;
    spec.bore.heading_deg = 45.0 * static_cast<double>(run);
    const SimulatedCrossing sim = simulate_crossing(spec);
    std::vector<PathFix> fixes = sim.fixes;
    const std::size_t which = run % fixes.size();
    fixes[which].coil_N.y() += 10.0;
    const FusedPath f = *fused_crossing(spec, &fixes).path.fused;
    for (std::size_t i = 0; i < fixes.size(); ++i) EXPECT_EQ(f.fixes[i].used, i != which) << "run " << run << " fix " << i;
    expect_consistent(f, 1e-3, "run " + std::to_string(run));
  }
}

// When most fixes disagree with the survey and with each other, there is no path: fixes in
// another frame (every coil 50 m off, as from another origin), a lone fix 100 m off, fixes of
// the entry's frame on a path that starts at its first station (no tie-on). A relative vector
// beyond the tracker's reach (15 km: mm for m) is refused outright.
TEST(PathFusion, FixesThatMostlyDisagreeAreRefused) {
  CrossingSpec spec;
  spec.bore.seed = 31;
  const SimulatedCrossing sim = simulate_crossing(spec);
  std::vector<PathFix> off = sim.fixes;
  for (auto& f : off) f.coil_N += Eigen::Vector3d(30.0, 40.0, 0.0);
  EXPECT_THROW(fused_crossing(spec, &off), InconsistentError);
  std::vector<PathFix> lone{sim.fixes[2]};
  lone[0].coil_N.x() += 100.0;
  EXPECT_THROW(fused_crossing(spec, &lone), InconsistentError);
  const ErrorModel model = parse_error_model(sim.model_csv, "<crossing model>");
  BorePathOptions o;
  o.uncertainty = options_for(model);  // no tie-on: the path starts at the first station
  EXPECT_THROW(compute_bore_path(sim.stations, model, sim.reference, o, {}, sim.fixes), InconsistentError);
  std::vector<PathFix> far = sim.fixes;
  far[1].rel_N *= 1000.0;
  EXPECT_THROW(fused_crossing(spec, &far), ArgumentError);
}

// Stations and fixes whose md are in feet read with a reference in metres (the path 3.28 times
// too long): refused, and the message says that the fixes fit the path with its md in ft.
TEST(PathFusion, MdInFeetWithAReferenceInMetresIsNamed) {
  CrossingSpec spec;
  spec.bore.seed = 51;
  const SimulatedCrossing sim = simulate_crossing(spec);
  const double md0 = sim.tie_on.station.md_m;
  SimulatedCrossing ft = sim;
  for (auto& s : ft.stations) s.md_m = md0 + (s.md_m - md0) / 0.3048;
  for (auto& f : ft.fixes) f.md_m = md0 + (f.md_m - md0) / 0.3048;
  const ErrorModel model = parse_error_model(sim.model_csv, "<crossing model>");
  BorePathOptions o;
  o.uncertainty = options_for(model);
  o.tie_on = sim.tie_on;
  try {
    compute_bore_path(ft.stations, model, sim.reference, o, {}, ft.fixes);
    ADD_FAILURE() << "fused";
  } catch (const InconsistentError& e) {
    EXPECT_NE(std::string(e.what()).find("if its md were in ft"), std::string::npos) << e.what();
  }
  // in metres, as simulated: no refusal
  EXPECT_NO_THROW(compute_bore_path(sim.stations, model, sim.reference, o, {}, sim.fixes));
}

// A fix moved to the first station's md (its coil 150 m or more from where the path puts the
// unit plus the tracker's vector): left out, the path as without it.
TEST(PathFusion, AFixAtTheWrongMdIsLeftOut) {
  CrossingSpec spec;
  spec.bore.seed = 41;
  const SimulatedCrossing sim = simulate_crossing(spec);
  std::vector<PathFix> fixes = sim.fixes;
  fixes[3].md_m = sim.stations.front().md_m;
  const Fused moved = fused_crossing(spec, &fixes);
  std::vector<PathFix> without = sim.fixes;
  without.erase(without.begin() + 3);
  const Fused clean = fused_crossing(spec, &without);
  EXPECT_FALSE(moved.path.fused->fixes[3].used);
  for (std::size_t k = 0; k < sim.stations.size(); ++k)
    EXPECT_LE((moved.path.fused->position_N[k] - clean.path.fused->position_N[k]).norm(), 1e-6) << k;
}

// Monte Carlo of the outlier logic: crossings of 6–12 coils with 0–3 of them gross (the coil
// 1–5 m off horizontally, in any direction). In at least 95 % of the runs no gross fix is kept
// and no good one left out; in every run every station's fused horizontal error lies within 4×
// its stated σ (the σ of the ellipse's major axis). The Mahalanobis norm of the same errors is
// printed: it reaches 4.2 on these crossings with no gross fix at all (the fused ellipse holds
// 91 % where 95 % is claimed: MonteCarloOnCrossings), so the outlier logic adds nothing to it.
TEST(PathFusion, MonteCarloWithGrossFixes) {
  int clean_runs = 0, runs = 0, gross_kept = 0, good_dropped = 0;
  double worst = 0, worst_mahalanobis = 0;
  for (std::uint64_t run = 0; run < 60; ++run) {
    std::mt19937_64 rng(run * 104729 + 7);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    CrossingSpec spec;
    spec.bore.seed = 3000 + run;
    spec.bore.heading_deg = 360.0 * U(rng);
    const int coils = 6 + static_cast<int>(run % 7);
    spec.bore.length_m = 1000 + 500 * U(rng);
    spec.coil_spacing_m = spec.bore.length_m / (coils + 0.5);
    const SimulatedCrossing sim = simulate_crossing(spec);
    std::vector<PathFix> fixes = sim.fixes;
    const int n_gross = static_cast<int>(run % 4);
    std::vector<bool> gross(fixes.size(), false);
    for (int g = 0; g < n_gross; ++g) {
      std::size_t i = static_cast<std::size_t>(U(rng) * static_cast<double>(fixes.size())) % fixes.size();
      while (gross[i]) i = (i + 1) % fixes.size();
      gross[i] = true;
      const double a = 2 * kPi * U(rng), d = 1.0 + 4.0 * U(rng);
      fixes[i].coil_N += Eigen::Vector3d(d * std::cos(a), d * std::sin(a), 0.0);
    }
    const Fused f = fused_crossing(spec, &fixes);
    bool clean = true;
    for (std::size_t i = 0; i < fixes.size(); ++i) {
      gross_kept += gross[i] && f.path.fused->fixes[i].used;
      good_dropped += !gross[i] && !f.path.fused->fixes[i].used;
      clean &= f.path.fused->fixes[i].used != gross[i];
    }
    clean_runs += clean;
    ++runs;
    for (std::size_t k = 0; k < sim.stations.size(); ++k) {
      const Eigen::Vector2d d = (f.path.fused->position_N[k] - sim.truth_N[k]).head<2>();
      const Eigen::Matrix2d C = f.path.fused->covariance_N[k].topLeftCorner<2, 2>();
      worst_mahalanobis = std::max(worst_mahalanobis, std::sqrt(d.dot(C.inverse() * d)));
      worst = std::max(worst, d.norm() / std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(C).eigenvalues()[1]));
    }
  }
  std::printf("%d of %d runs with every verdict right (%d gross fixes kept, %d good ones left out); worst station "
              "%.2f σ_max off (Mahalanobis %.2f)\n",
              clean_runs, runs, gross_kept, good_dropped, worst, worst_mahalanobis);
  EXPECT_GE(clean_runs, 0.95 * runs);
  EXPECT_LE(worst, 4.0);
}

// The tool in the hole (crossings that carry it: the housing's sag drawn with σ 0.25° × sin I
// per crossing, its tilt 0.07° per station, each station's md off by 2 cm, the md stretch of
// 500 ppm): the fused path within 0.05 m median and 0.15 m 95th; its 95 % interval holding
// 85–99.5 % of the stations along the hole, laterally and vertically each; and the mean of the
// 3-D normalised error d² within 0.75–1.25 of its expected 3. The housing askew in its hole
// measures its own attitude and the coil in its frame right: only the attitude's errors turn a
// fix (turns_measured_attitude).
TEST(PathFusion, MonteCarloWithTheToolInTheHole) {
  std::vector<double> err;
  std::array<int, 3> inside{0, 0, 0};
  double d2 = 0;
  int total = 0;
  for (std::uint64_t run = 0; run < 30; ++run) {
    CrossingSpec spec;
    spec.bore.seed = 500 + run;
    spec.bore.heading_deg = 12.0 * static_cast<double>(run);
    spec.bore.declination_deg = -8.0 + 0.5 * static_cast<double>(run);
    spec.tool_sag_deg = 0.25;
    spec.tool_misalignment_deg = 0.07;
    spec.md_sigma_m = 0.02;
    const Fused f = fused_crossing(spec);
    for (std::size_t k = 0; k < f.sim.stations.size(); ++k) {
      const Eigen::Vector3d e = f.path.fused->position_N[k] - f.sim.truth_N[k];
      const Eigen::Matrix3d& C = f.path.fused->covariance_N[k];
      const double inc = f.sim.stations[k].inclination_rad, az = f.sim.stations[k].azimuth_rad;
      const Eigen::Vector3d t = bore_tangent(inc, az), lateral = bore_right(az), up = t.cross(lateral).normalized();
      const std::array<Eigen::Vector3d, 3> axes{t, lateral, up};
      for (std::size_t a = 0; a < 3; ++a) inside[a] += std::abs(axes[a].dot(e)) <= 1.959964 * std::sqrt(axes[a].dot(C * axes[a]));
      d2 += e.dot(C.ldlt().solve(e));
      err.push_back(e.norm());
      ++total;
    }
  }
  const double mean_d2 = d2 / total;
  std::printf("tool in the hole: fused median %.3f m, p95 %.3f m; 95 %% intervals hold %.1f %% along, %.1f %% lateral, "
              "%.1f %% vertical; mean d² %.2f (3 expected)\n",
              quantile(err, 0.5), quantile(err, 0.95), 100.0 * inside[0] / total, 100.0 * inside[1] / total,
              100.0 * inside[2] / total, mean_d2);
  EXPECT_LE(quantile(err, 0.5), 0.05);
  EXPECT_LE(quantile(err, 0.95), 0.15);
  for (int a = 0; a < 3; ++a) {
    EXPECT_GE(100.0 * inside[a] / total, 85.0) << a;
    EXPECT_LE(100.0 * inside[a] / total, 99.5) << a;
  }
  EXPECT_GE(mean_d2, 0.75 * 3);
  EXPECT_LE(mean_d2, 1.25 * 3);
}

// A coil at every station (about 104 good fixes per crossing): each selection says its
// threshold (Šidák over the fixes), does not stop at its limit, and keeps every fix in all but
// at most one of 40 runs; the fixes' leave-one-out d² averages 3 (their χ²(3)) within 10 %.
// (The policy's family-wise rate itself: FixSelection.FamilyWiseFalseAlarm.)
TEST(PathFusion, ManyGoodFixesAreKeptFamilyWise) {
  int runs_with_a_drop = 0;
  double loo_d2 = 0;
  int beyond = 0;  // beyond χ²(3) at 1e-3
  int loo_n = 0;
  for (std::uint64_t run = 0; run < 40; ++run) {
    CrossingSpec spec;
    spec.bore.seed = 700 + run;
    spec.bore.heading_deg = 9.0 * static_cast<double>(run);
    spec.coil_spacing_m = spec.bore.spacing_m;
    const Fused f = fused_crossing(spec);
    const FixSelectionSummary& s = f.path.fused->summary;
    ASSERT_GE(s.fixes, 100u);
    EXPECT_NEAR(s.per_fix_probability, 1 - std::pow(1 - 1e-3, 1.0 / static_cast<double>(s.fixes)), 1e-12);
    EXPECT_FALSE(s.stopped_at_limit);
    runs_with_a_drop += s.used < s.fixes ? 1 : 0;
    for (const auto& r : f.path.fused->fixes) loo_d2 += r.normalised * r.normalised, ++loo_n, beyond += r.normalised * r.normalised > 16.266;
  }
  std::printf("leave-one-out d²: mean %.2f (3 expected), %d of %d beyond the 1e-3 tail\n", loo_d2 / loo_n, beyond, loo_n);
  std::printf("runs leaving a good fix out: %d of 40\n", runs_with_a_drop);
  EXPECT_LE(runs_with_a_drop, 1);
  EXPECT_NEAR(loo_d2 / loo_n, 3.0, 0.3);
}
