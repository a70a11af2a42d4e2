// The path's nearest point against a brute-force search: every course's arc sampled densely
// (point_at_md every 1/200 of a course), then refined; the locator leaves out blocks and courses
// by a bound and must still find the same point.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/borepath/path_locator.hpp"

namespace hddcal {
namespace {

/// A winding bore of `n` stations, 9.6 m apart, that turns back on itself (an S and a loop):
/// points near two far-apart parts of it.
std::vector<BoreStation> winding(std::size_t n, std::mt19937_64& rng) {
  std::normal_distribution<double> wander(0.0, deg2rad(1.5));
  std::vector<BoreStation> s;
  double inc = kPi / 2, az = 0.3;
  for (std::size_t k = 0; k < n; ++k) {
    s.push_back({9.6 * static_cast<double>(k), inc, az, ""});
    inc = std::clamp(inc + 0.3 * wander(rng), deg2rad(60), deg2rad(120));
    az += wander(rng) + (k < n / 2 ? deg2rad(1.2) : -deg2rad(0.8));  // a loop, then back
  }
  return s;
}

/// The nearest point's squared distance by dense sampling of every arc.
double brute_force(const std::vector<BoreStation>& s, const std::vector<Eigen::Vector3d>& p, const Eigen::Vector3d& x) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < s.size(); ++k)
    for (int j = 0; j <= 200; ++j) {
      const double md = s[k - 1].md_m + (s[k].md_m - s[k - 1].md_m) * j / 200.0;
      best = std::min(best, (point_at_md(s, p, md).position_N - x).squaredNorm());
    }
  return best;
}

TEST(PathLocator, FindsTheNearestPointOfAWindingBoreAsABruteForceSearch) {
  std::mt19937_64 rng(17);
  const std::vector<BoreStation> s = winding(300, rng);
  const std::vector<Eigen::Vector3d> p = minimum_curvature(s);
  const PathLocator locator(s, p);
  std::uniform_int_distribution<std::size_t> station(0, s.size() - 1);
  std::normal_distribution<double> off(0.0, 40.0);
  for (int q = 0; q < 40; ++q) {
    const Eigen::Vector3d x = p[station(rng)] + Eigen::Vector3d(off(rng), off(rng), 0.2 * off(rng));
    const PathPoint c = locator.closest(x);
    const double d = (c.position_N - x).norm(), brute = std::sqrt(brute_force(s, p, x));
    // The sampled search is within the dense sampling's spacing of the true nearest point
    // (9.6 m / 200 = 4.8 cm: at most ~0.3 mm farther a metre off it), and never nearer than a point that lies on the path.
    EXPECT_LE(d, brute + 1e-6) << "query " << q;
    EXPECT_GE(d, brute - 1e-3) << "query " << q;
    // The point it gives is the path's own at its md.
    EXPECT_NEAR((point_at_md(s, p, c.md_m).position_N - c.position_N).norm(), 0.0, 1e-9);
  }
}

TEST(PathLocator, OnePointQueriesAgreeWithTheLocator) {
  // closest_point and deviation_from_plan for one point are the locator's.
  std::mt19937_64 rng(5);
  const std::vector<BoreStation> s = winding(100, rng);
  const std::vector<Eigen::Vector3d> p = minimum_curvature(s);
  const PathLocator locator(s, p);
  const Eigen::Vector3d x = p[40] + Eigen::Vector3d(1.0, -2.0, 0.5);
  EXPECT_NEAR(closest_point(s, p, x).md_m, locator.closest(x).md_m, 1e-12);
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity();
  EXPECT_NEAR(deviation_from_plan(s, p, x, cov).distance_m, deviation_from_plan(locator, x, cov).distance_m, 1e-12);
  // The offset is across the path at its nearest point: |along| ≪ the offset (m).
  EXPECT_LT(std::abs(deviation_from_plan(locator, x, cov).along_m), 1e-4);
}

}  // namespace
}  // namespace hddcal
