// Two bores meeting (navigation/borepath/intersect.hpp) on simulated intersects
// (simulate_intersect): B − A against the simulator's truth, its covariance's coverage, the
// fused stations of both bores, a gross ranging fix left out.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"
#include "hddcal/navigation/borepath/intersect.hpp"
#include "hddcal/simulation/intersect_simulation.hpp"

namespace hddcal {
namespace {

/// A random intersect as the acceptance asks for: 800–1600 m apart, the ends 4–30 m apart, a
/// random heading, the survey errors' default σ.
IntersectSimSpec random_intersect(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 7919 + 1);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  IntersectSimSpec s;
  s.crossing.bore.seed = seed;
  s.crossing.bore.length_m = 800 + 800 * U(rng);
  s.crossing.bore.heading_deg = 360 * U(rng);
  s.crossing.bore.declination_deg = -20 + 40 * U(rng);
  s.gap_m = 4 + 26 * U(rng);
  s.meet_fraction = 0.3 + 0.4 * U(rng);
  return s;
}

IntersectOptions options_of(const SimulatedIntersect& x, const ErrorModel& model) {
  IntersectOptions o;
  o.uncertainty_a = o.uncertainty_b = options_for(model);
  o.tie_on_a = x.tie_on_a, o.tie_on_b = x.tie_on_b;
  return o;
}

struct Outcome {
  double error = 0, survey_error = 0, m2 = 0;  ///< |B − A error| (m), the survey alone's, the squared Mahalanobis norm
};

/// Per station of both bores within `last_m` of each bore's end: the squared Mahalanobis norm
/// of the fused position's error (3 dof).
void station_m2(const Intersection& r, const SimulatedIntersect& x, double last_m, std::vector<double>& out) {
  for (const auto& [path, stations, truth] : {std::tuple{&r.a, &x.a, &x.a_truth_N}, std::tuple{&r.b, &x.b, &x.b_truth_N}})
    for (std::size_t k = 0; k < stations->size(); ++k) {
      if ((*stations)[k].md_m < stations->back().md_m - last_m) continue;
      const Eigen::Vector3d e = path->position_N()[k] - (*truth)[k];
      out.push_back(e.dot(path->covariance_N()[k].ldlt().solve(e)));
    }
}

Outcome run(const IntersectSimSpec& spec, Intersection* keep = nullptr, SimulatedIntersect* sim = nullptr) {
  const SimulatedIntersect x = simulate_intersect(spec);
  const ErrorModel model = parse_error_model(x.model_csv, "model");
  const Intersection r = intersect_bores(x.a, model, x.b, model, x.reference, options_of(x, model), x.fixes);
  Outcome o;
  const Eigen::Vector3d e = r.meeting.b_minus_a - x.b_minus_a_true;
  o.error = e.norm();
  o.survey_error = (r.meeting.b_minus_a_survey - x.b_minus_a_true).norm();
  o.m2 = e.dot(r.meeting.covariance.ldlt().solve(e));
  if (keep) *keep = r;
  if (sim) *sim = x;
  return o;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1)))];
}

TEST(Intersect, RangingFixesRoundTripThroughTheirWriter) {
  const SimulatedIntersect x = simulate_intersect(random_intersect(1));
  const std::vector<RangingFix> back = parse_ranging_fixes(x.ranging_csv, "r.csv", {}, {});
  ASSERT_EQ(back.size(), x.fixes.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_NEAR((back[i].rel_N - x.fixes[i].rel_N).norm(), 0.0, 1e-6);
    EXPECT_TRUE(back[i].rel_covariance_N.isApprox(x.fixes[i].rel_covariance_N, 1e-14));
    EXPECT_DOUBLE_EQ(back[i].md_b, x.fixes[i].md_b);
  }
}

// The acceptance (docs/intersect.md): over simulated intersects B − A's error has a median ≤
// 0.10 m and a 95th percentile ≤ 0.30 m where the survey alone is metres off; its 95 % region
// holds ≥ 85 % of the cases and is no more than twice too wide (mean squared normalised error
// ≥ 0.75 of its expected value 3).
TEST(Intersect, MeetingOfSimulatedIntersectsIsRightWithAnHonestRegion) {
  std::vector<double> err, survey, m2, stations;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Intersection r;
    SimulatedIntersect x;
    const Outcome o = run(random_intersect(seed), &r, &x);
    err.push_back(o.error), survey.push_back(o.survey_error), m2.push_back(o.m2);
    station_m2(r, x, 100.0, stations);
  }
  const double stations_inside =
      static_cast<double>(std::count_if(stations.begin(), stations.end(), [](double x) { return x <= 7.815; })) /
      static_cast<double>(stations.size());
  EXPECT_GE(stations_inside, 0.85);
  const double inside = static_cast<double>(std::count_if(m2.begin(), m2.end(), [](double x) { return x <= 7.815; })) /
                        static_cast<double>(m2.size());
  double mean_m2 = 0;
  for (double x : m2) mean_m2 += x / static_cast<double>(m2.size());
  RecordProperty("median_m", std::to_string(percentile(err, 0.5)));
  std::printf("B - A: median %.3f m, 95th %.3f m; survey alone median %.2f m; 95 %% region holds %.1f %%; mean m2 %.2f; "
              "stations in the last 100 m held %.1f %%\n",
              percentile(err, 0.5), percentile(err, 0.95), percentile(survey, 0.5), 100 * inside, mean_m2,
              100 * stations_inside);
  EXPECT_LE(percentile(err, 0.5), 0.10);
  EXPECT_LE(percentile(err, 0.95), 0.30);
  EXPECT_GE(percentile(survey, 0.5), 10 * percentile(err, 0.5));
  EXPECT_GE(inside, 0.85);
  EXPECT_GE(mean_m2 / 3.0, 0.75);
}

TEST(Intersect, AGrossRangingFixIsLeftOutAndNamed) {
  IntersectSimSpec spec = random_intersect(5);
  spec.bad_fix = 1;
  spec.bad_fix_m = 2.0;  // a fix 2 m off: a misread, a reflection
  Intersection r;
  SimulatedIntersect x;
  const Outcome o = run(spec, &r, &x);
  ASSERT_EQ(r.fixes.size(), x.fixes.size());
  for (std::size_t f = 0; f < r.fixes.size(); ++f) EXPECT_EQ(r.fixes[f].used, f != 1) << "fix " << f;
  EXPECT_GT(r.fixes[1].normalised, 10.0);
  EXPECT_LT(o.error, 0.3);  // the others still meet B
}

TEST(Intersect, TheSteerInTheDrillersWords) {
  // A drilled east, level, to 90 m; B drilled west from 200 m east, 3 m to the north, its bit at
  // 100 m east. From A's end B's bit is 10 m ahead and 3 m left (looking east, north is left):
  // toolface 270° (turn left); the arc tangent to A through B turns by 2 atan(3/10) = 33.40°,
  // and B's hole back from its bit runs east, A's direction at the start: the stab-in is that turn.
  std::vector<BoreStation> a, b;
  for (int k = 0; k <= 9; ++k) a.push_back({10.0 * k, deg2rad(90.0), deg2rad(90.0), ""});
  for (int k = 0; k <= 10; ++k) b.push_back({10.0 * k, deg2rad(90.0), deg2rad(270.0), ""});
  const ErrorModel model = builtin_rev5_model();
  IntersectOptions o;
  o.uncertainty_a = o.uncertainty_b = options_for(model);
  o.tie_on_a.station = a.front();
  o.tie_on_b.station = b.front();
  o.tie_on_b.position_N = Eigen::Vector3d(3.0, 200.0, 0.0);
  RangingFix f;
  f.md_a = 90.0, f.md_b = 100.0;
  f.rel_N = Eigen::Vector3d(3.0, 10.0, 0.0);
  f.rel_covariance_N = Eigen::Matrix3d::Identity() * 1e-4;
  const Meeting m = intersect_bores(a, model, b, model, SiteReference{}, o, {f}).meeting;
  EXPECT_NEAR(m.ahead_m, 10.0, 1e-3);
  EXPECT_NEAR(m.right_m, -3.0, 1e-3);
  EXPECT_NEAR(m.up_m, 0.0, 1e-3);
  EXPECT_NEAR(m.toolface_deg, 270.0, 0.01);
  EXPECT_EQ(m.turn, "turn left");
  EXPECT_NEAR(m.stab_in_deg, rad2deg(2 * std::atan(0.3)), 0.01);
  EXPECT_NEAR(m.b_azimuth_deg, 270.0, 1e-9);
  // The dogleg: 33.40° over the arc's length |d| θ / sin θ, per 30 m.
  const double theta = std::atan(0.3), len = std::hypot(3.0, 10.0);
  EXPECT_NEAR(m.dogleg_deg_per_30m, rad2deg(2 * theta) / (len * theta / std::sin(theta)) * 30.0, 0.01);
  EXPECT_NE(m.words.find("3.00 m left"), std::string::npos) << m.words;
}

}  // namespace
}  // namespace hddcal
