// The bore-path pipeline: where the path starts. Checked against closed forms: a
// straight hold from a tie-on is the tie-on plus md × tangent; without a tie-on the first
// station is the origin; the tie-on itself carries no error (an error-free course before
// the first station adds nothing); a plan equal to the survey deviates by nothing, one tied on
// 2 m deeper reads 2 m high.
#include "hddcal/navigation/borepath/path_pipeline.hpp"

#include <gtest/gtest.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/bore_stations_csv.hpp"

using namespace hddcal;

namespace {

/// A hold at inclination `inc_deg`, true azimuth `az_deg`, stations every 9.6 m from `md0`.
std::vector<BoreStation> hold(double md0, double inc_deg, double az_deg, int n) {
  std::vector<BoreStation> s;
  for (int k = 0; k < n; ++k) s.push_back({md0 + 9.6 * k, deg2rad(inc_deg), deg2rad(az_deg), ""});
  return s;
}

/// One systematic azimuth term of 0.1° (a declination error): it turns every course alike.
ErrorModel azimuth_model() {
  return parse_error_model("Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\n"
                           "AZ,0.1,deg,S,0,0,1\n",
                           "<test model>");
}

TieOn tie(double md, double inc_deg, double az_deg, const Eigen::Vector3d& at) {
  TieOn t;
  t.station = {md, deg2rad(inc_deg), deg2rad(az_deg), ""};
  t.position_N = at;
  return t;
}

}  // namespace

TEST(PathPipeline, WithoutATieOnTheFirstStationIsTheOrigin) {
  // A first station at md 19.2 lies at (0, 0, 0), not at TVD 19.2 (a vertical hole above it).
  const auto s = hold(19.2, 78.0, 90.0, 6);
  const BorePath p = compute_bore_path(s, azimuth_model(), SiteReference{}, {});
  const Eigen::Vector3d t = bore_tangent(deg2rad(78.0), deg2rad(90.0));
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_LT((p.survey.position_N[k] - (s[k].md_m - 19.2) * t).norm(), 1e-9) << k;
    EXPECT_NEAR(p.survey.tvd_m[k], p.survey.position_N[k].z(), 1e-12);
  }
  EXPECT_NEAR(p.survey.tvd_m.front(), 0.0, 1e-12);
}

TEST(PathPipeline, TieOnPlacesTheHoldAndAddsItsCourse) {
  // The entry at (10, 20, 0.5) m, md 0, on the same hold: station k is at the entry plus md ×
  // tangent. The course entry → first station is surveyed, so the first station's covariance
  // is that of a course of 19.2 m: the systematic azimuth error 0.1° × horizontal offset.
  const auto s = hold(19.2, 78.0, 90.0, 6);
  BorePathOptions o;
  const Eigen::Vector3d entry(10.0, 20.0, 0.5);
  o.tie_on = tie(0.0, 78.0, 90.0, entry);
  const BorePath p = compute_bore_path(s, azimuth_model(), SiteReference{}, o);
  const Eigen::Vector3d t = bore_tangent(deg2rad(78.0), deg2rad(90.0));
  ASSERT_EQ(p.survey.position_N.size(), s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_LT((p.survey.position_N[k] - (entry + s[k].md_m * t)).norm(), 1e-9) << k;
    EXPECT_NEAR(p.survey.tvd_m[k], entry.z() + s[k].md_m * t.z(), 1e-9);
    // Heading east, an azimuth error moves the station north by h δ (h the horizontal offset).
    const double h = s[k].md_m * std::sin(deg2rad(78.0)), sigma = h * deg2rad(0.1);
    EXPECT_NEAR(std::sqrt(p.survey.covariance_N[k](0, 0)), sigma, 1e-9 + 1e-6 * sigma) << k;
  }
  // A tie-on at the first station's md puts the first station there, its covariance zero.
  o.tie_on = tie(19.2, 78.0, 90.0, entry);
  const BorePath q = compute_bore_path(s, azimuth_model(), SiteReference{}, o);
  EXPECT_LT((q.survey.position_N.front() - entry).norm(), 1e-12);
  EXPECT_NEAR(q.survey.covariance_N.front().norm(), 0.0, 1e-15);
  // Beyond the first station, not finite, or turned round: refused.
  o.tie_on = tie(30.0, 78.0, 90.0, entry);
  EXPECT_THROW(compute_bore_path(s, azimuth_model(), SiteReference{}, o), ArgumentError);
  o.tie_on = tie(0.0, 78.0, 90.0, Eigen::Vector3d(std::nan(""), 0, 0));
  EXPECT_THROW(compute_bore_path(s, azimuth_model(), SiteReference{}, o), ArgumentError);
  o.tie_on = tie(0.0, 180.0 - 78.0, 270.0, entry);  // exactly the other way
  EXPECT_THROW(compute_bore_path(s, azimuth_model(), SiteReference{}, o), ArgumentError);
}

TEST(PathPipeline, PlanTiedToTheSurveyOrAtItsOwnTieOn) {
  // A level run heading east, from md 0; the plan the same stations.
  const auto s = hold(0.0, 90.0, 90.0, 8);
  BorePathOptions o;
  o.tie_on = tie(0.0, 90.0, 90.0, Eigen::Vector3d(0, 0, 15));
  const BorePath same = compute_bore_path(s, azimuth_model(), SiteReference{}, o, s);
  for (const auto& d : same.deviations) {
    EXPECT_NEAR(d.high_m, 0.0, 1e-9);
    EXPECT_NEAR(d.right_m, 0.0, 1e-9);
  }
  // The plan tied on at 17 m: every station 2 m above it.
  o.plan_tie_on = tie(0.0, 90.0, 90.0, Eigen::Vector3d(0, 0, 17));
  const BorePath deeper = compute_bore_path(s, azimuth_model(), SiteReference{}, o, s);
  for (const auto& d : deeper.deviations) EXPECT_NEAR(d.high_m, 2.0, 1e-9);
  EXPECT_NEAR(deeper.plan_N.front().z(), 17.0, 1e-12);
  // Without a plan tie-on, a plan that starts 9.6 m before the survey's tie-on is shifted so
  // that its point at the tie-on's md lies at the tie-on.
  BorePathOptions tied;
  tied.tie_on = tie(9.6, 90.0, 90.0, Eigen::Vector3d(0, 0, 15));
  const auto from_9_6 = hold(19.2, 90.0, 90.0, 6);
  const BorePath p = compute_bore_path(from_9_6, azimuth_model(), SiteReference{}, tied, s);
  EXPECT_LT((point_at_md(p.plan_stations, p.plan_N, 9.6).position_N - Eigen::Vector3d(0, 0, 15)).norm(), 1e-9);
  for (const auto& d : p.deviations) EXPECT_NEAR(d.high_m, 0.0, 1e-9);
}

TEST(PathPipeline, TieOnFromTheCommandLineReadsAsAStationRow) {
  // In feet with a grid reference: md × 0.3048, azimuth + convergence; positions in metres.
  const StationUnits ft{0.3048, deg2rad(1.5), {}};
  const TieOn t = tie_on_from({100.0, 78.0, 90.0, 1.0, 2.0, 3.0}, ft, "--tie-on");
  EXPECT_NEAR(t.station.md_m, 30.48, 1e-12);
  EXPECT_NEAR(rad2deg(t.station.azimuth_rad), 91.5, 1e-12);
  EXPECT_EQ(t.position_N, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_THROW(tie_on_from({1.0, 2.0, 3.0}, ft, "--tie-on"), ArgumentError);
  EXPECT_THROW(tie_on_from({0.0, 181.0, 0.0, 0.0, 0.0, 0.0}, ft, "--tie-on"), ArgumentError);
  EXPECT_THROW(tie_on_from({0.0, 90.0, 0.0, 1e300, 0.0, 0.0}, ft, "--tie-on"), ArgumentError);
}


// A path taken on to stations appended beyond its fixes (extend_bore_path) is the path computed
// from scratch on all of them: a bending bore under ISCWSA's Rev5 model, from a tie-on before
// its first station (prepended), with a plan and three coil fixes within its first 40 stations,
// grown to 60.
TEST(PathPipeline, ExtendedBeyondItsFixesItIsThePathComputedAgain) {
  std::vector<BoreStation> s;
  for (int k = 0; k < 60; ++k) s.push_back({9.6 + 9.6 * k, deg2rad(80.0 + 0.2 * k), deg2rad(30.0 + 0.15 * k), ""});
  const std::vector<BoreStation> plan = hold(0.0, 88.0, 35.0, 70);
  const ErrorModel model = builtin_rev5_model();
  SiteReference ref;
  ref.field_nT = 49000, ref.dip_rad = deg2rad(66.0), ref.declination_rad = deg2rad(4.0), ref.latitude_rad = deg2rad(52.0);
  BorePathOptions o;
  o.uncertainty = options_for(model);
  o.tie_on = tie(0.0, 80.0, 30.0, Eigen::Vector3d(0, 0, 1));
  const std::vector<BoreStation> first(s.begin(), s.begin() + 40);
  const BorePath survey = compute_bore_path(first, model, ref, o);
  std::vector<PathFix> fixes;
  for (const double md : {100.0, 250.5, 384.0}) {
    PathFix f;
    f.md_m = md;
    f.rel_N = Eigen::Vector3d(1.0, -2.0, -10.0);
    f.coil_N = point_at_md(first, survey.survey.position_N, md).position_N + f.rel_N + Eigen::Vector3d(0.1, -0.2, 0.05);
    f.rel_covariance_N = Eigen::Vector3d(0.01, 0.02, 0.04).asDiagonal();
    f.coil_sigma_m = 0.02;
    fixes.push_back(f);
  }
  const BorePath before = compute_bore_path(first, model, ref, o, plan, fixes);
  ASSERT_TRUE(before.fused && before.fused->tail);
  const std::optional<BorePath> grown = extend_bore_path(before, s, model, ref, o, fixes);
  ASSERT_TRUE(grown);
  const BorePath whole = compute_bore_path(s, model, ref, o, plan, fixes);
  ASSERT_EQ(grown->position_N().size(), s.size());
  ASSERT_EQ(grown->deviations.size(), s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_LT((grown->position_N()[k] - whole.position_N()[k]).norm(), 1e-9) << k;
    EXPECT_LT((grown->covariance_N()[k] - whole.covariance_N()[k]).norm(), 1e-9 * whole.covariance_N()[k].norm()) << k;
    EXPECT_NEAR(grown->deviations[k].right_m, whole.deviations[k].right_m, 1e-9) << k;
    EXPECT_NEAR(grown->deviations[k].sigma_high_m, whole.deviations[k].sigma_high_m, 1e-9) << k;
  }
  // The fixes moved the path: the extension carries what they said on to the new stations.
  EXPECT_GT((whole.position_N().back() - whole.survey.position_N.back()).norm(), 0.05);
  // Other fixes than it was fused with: not an extension.
  EXPECT_FALSE(extend_bore_path(before, s, model, ref, o, std::vector<PathFix>(fixes.begin(), fixes.end() - 1)));
}
