// The closest approach searched continuously (navigation/borepath/separation.hpp, well_arcs.hpp;
// docs/anticollision.md): the least separation factor reported is never above a dense
// brute-force search along both wells' arcs (the reference every 2 cm, the offset every 2 cm
// then refined), on closed-form geometries (parallel bores from their entry, a crossing at 83°)
// and on random pairs of HDD bores (under-crossings, parallel ducts, crossings, sidetracks).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hddcal/core/rotation.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/borepath/separation.hpp"

namespace hddcal {
namespace {

/// Stations every `step` m from md `step` to `length`, the direction from `dir(md)` (inc, az; deg).
template <class Dir>
std::vector<BoreStation> bore(double length, double step, Dir dir) {
  std::vector<BoreStation> s;
  for (double md = step; md <= length + 1e-9; md += step) {
    const auto [inc, az] = dir(md);
    s.push_back({md, deg2rad(inc), deg2rad(az), std::to_string(md)});
  }
  return s;
}

WellArcs arcs_of(const std::vector<BoreStation>& st, const TieOn& tie) {
  BorePathOptions o;
  const ErrorModel model = builtin_rev5_model();
  o.uncertainty = options_for(model);
  o.uncertainty.per_source = false;
  o.tie_on = tie;
  return well_arcs(st, compute_bore_path(st, model, SiteReference{}, o), tie);
}

/// The least SF by brute force: the reference every `h` m (2 cm) along its arcs from its tie-on,
/// each against the offset's nearest point (every `h_off` m along its arcs, then a ternary
/// search about the best sample); the rule as `o`.
double brute_least_sf(const WellArcs& ref, const WellArcs& off, const SeparationOptions& o, double h = 0.02,
                      double h_off = 0.1) {
  const double o0 = off.stations.front().md_m, o1 = off.stations.back().md_m;
  std::vector<double> omd;
  std::vector<Eigen::Vector3d> op;
  for (double md = o0; md <= o1 + 1e-9; md += h_off) omd.push_back(md), op.push_back(point_at_md(off.stations, off.position_N, md).position_N);
  double least = std::numeric_limits<double>::infinity();
  for (double md = ref.stations.front().md_m; md <= ref.stations.back().md_m + 1e-9; md += h) {
    const WellPoint p = well_point(ref, md);
    std::size_t best = 0;
    for (std::size_t j = 1; j < op.size(); ++j)
      if ((op[j] - p.position_N).squaredNorm() < (op[best] - p.position_N).squaredNorm()) best = j;
    double a = omd[best > 0 ? best - 1 : 0], b = omd[std::min(best + 1, omd.size() - 1)];
    const auto d2 = [&](double m) { return (point_at_md(off.stations, off.position_N, m).position_N - p.position_N).squaredNorm(); };
    for (int it = 0; it < 50; ++it) {
      const double c = a + (b - a) / 3, e = b - (b - a) / 3;
      (d2(c) < d2(e) ? b : a) = d2(c) < d2(e) ? e : c;
    }
    const WellPoint q = well_point(off, 0.5 * (a + b));
    const Eigen::Vector3d d = q.position_N - p.position_N;
    const Eigen::Vector3d u = d / d.norm();
    const double s = std::sqrt(u.dot(p.covariance_N * u) + u.dot(q.covariance_N * u));
    least = std::min(least, (d.norm() - o.radius_reference_m - o.radius_offset_m - o.surface_margin_m) /
                                (o.k * std::hypot(s, o.sigma_pa_m)));
  }
  return least;
}

double least_sf(const std::vector<SeparationRow>& rows) {
  double least = std::numeric_limits<double>::infinity();
  for (const auto& r : rows) least = std::min(least, r.separation_factor);
  return least;
}

TEST(ClosestApproach, ParallelBoresAreClosestAtTheirEntryOnTheOffsetsFirstCourse) {
  // Two bores from entry pits 4.02 m apart, 12° down, the offset turning away 1° per 30 m: the
  // closest approach is at the entry, 4.02 m, on the offset's first course (tie-on to first
  // station), which a search of its stations alone does not see.
  TieOn ref, off;
  ref.station = {0.0, deg2rad(78.0), 0.0, "0"};
  off.station = {0.0, deg2rad(78.0), 0.0, "0"};
  off.position_N = Eigen::Vector3d(0.0, 4.02, 0.0);
  const auto rs = bore(96, 9.6, [](double) { return std::pair(78.0, 0.0); });
  const auto os = bore(120, 30.0, [](double md) { return std::pair(78.0, md / 30.0); });
  const WellArcs R = arcs_of(rs, ref), O = arcs_of(os, off);
  const SeparationOptions o;
  const auto rows = separation(R, O, o);
  // The reference's first station (9.6 m): the offset's nearest point on its first course, at
  // nearly the same md and 4.02 m away (the offset has turned 0.3° by then), not its first
  // station at 30 m (20.8 m away).
  const auto first = std::find_if(rows.begin(), rows.end(), [](const auto& r) { return r.kind == SeparationRow::Kind::Station; });
  EXPECT_NEAR(first->offset_md_m, 9.6, 0.05);
  // Closed form: the offset's first arc (dogleg β from 0° to 1° of azimuth at 78°, radius 30/β)
  // has moved δ = ρ(1 − cos(9.6/ρ)) to the right of its tangent by then.
  const double beta = std::acos(bore_tangent(deg2rad(78), 0).dot(bore_tangent(deg2rad(78), deg2rad(1)))), rho = 30 / beta;
  EXPECT_NEAR(first->distance_m, 4.02 + rho * (1 - std::cos(9.6 / rho)), 1e-3);
  EXPECT_EQ(first->direction, "right");
  EXPECT_NEAR(first->highside_deg, 90.0, 1.0);  // right of the reference: 3 o'clock
  const double brute = brute_least_sf(R, O, o);
  EXPECT_LE(least_sf(rows), brute + 1e-9);
  EXPECT_GE(least_sf(rows), brute - 1e-3);
}

TEST(ClosestApproach, ACrossingAt83DegreesIsFoundBetweenStations) {
  // The reference level at TVD 10 heading north; the offset level at TVD 12.5 crossing it at 83°
  // 4.4 m past a reference station (md 100 + 4.4): the closest approach, 2.5 m, lies between
  // stations, below the least SF at any station.
  TieOn ref, off;
  ref.station = {0.0, deg2rad(90.0), 0.0, "0"};
  ref.position_N = Eigen::Vector3d(0.0, 0.0, 10.0);
  const double cross = 104.4, theta = deg2rad(83.0);
  off.station = {0.0, deg2rad(90.0), theta, "0"};
  off.position_N = Eigen::Vector3d(cross - 60 * std::cos(theta), -60 * std::sin(theta), 12.5);
  const auto rs = bore(200, 10.0, [](double) { return std::pair(90.0, 0.0); });
  const auto os = bore(120, 10.0, [&](double) { return std::pair(90.0, 83.0); });
  const WellArcs R = arcs_of(rs, ref), O = arcs_of(os, off);
  const SeparationOptions o;
  const auto rows = separation(R, O, o);
  const auto minimum = std::min_element(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
    return a.separation_factor < b.separation_factor;
  });
  EXPECT_EQ(minimum->kind, SeparationRow::Kind::Minimum);
  EXPECT_NEAR(minimum->distance_m, 2.5, 0.01);  // closed form: the lines' vertical gap
  EXPECT_NEAR(minimum->md_m, cross, 0.5);
  EXPECT_EQ(minimum->direction, "below");
  double at_stations = std::numeric_limits<double>::infinity();
  for (const auto& r : rows)
    if (r.kind == SeparationRow::Kind::Station) at_stations = std::min(at_stations, r.separation_factor);
  EXPECT_LT(minimum->separation_factor, 0.9 * at_stations);
  const double brute = brute_least_sf(R, O, o);
  EXPECT_LE(minimum->separation_factor, brute + 1e-9);
  EXPECT_GE(minimum->separation_factor, brute - 0.01 * std::abs(brute) - 1e-3);
}

TEST(ClosestApproach, AnAsBuiltLineIsSearchedAlongItsStraightSegments) {
  // A gas main surveyed as three points (σ 0.3 m), bending at (50, 0, 12.5): its first segment
  // crosses under the bore (level at TVD 10, heading north from the origin) at right angles,
  // 2.5 m below at md 50; its second runs off north-east. Closed form at the crossing; the least
  // SF never above a brute force along both.
  TieOn ref;
  ref.station = {0.0, deg2rad(90.0), 0.0, "0"};
  ref.position_N = Eigen::Vector3d(0.0, 0.0, 10.0);
  const auto rs = bore(120, 9.6, [](double) { return std::pair(90.0, 0.0); });
  AsBuiltLine line;
  line.points_N = {{50.0, -40.0, 12.5}, {50.0, 0.0, 12.5}, {90.0, 40.0, 12.5}};
  line.sigma_N.assign(3, Eigen::Vector3d::Constant(0.3));
  const WellArcs R = arcs_of(rs, ref), L = polyline_arcs(line);
  EXPECT_NEAR(L.stations.back().md_m, 40.0 + std::hypot(40.0, 40.0), 1e-5);  // md: the length along the line (µm at a vertex)
  EXPECT_NEAR((L.position_N.back() - line.points_N.back()).norm(), 0.0, 1e-5);
  const SeparationOptions o;
  const auto rows = separation(R, L, o);
  const auto least = std::min_element(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
    return a.separation_factor < b.separation_factor;
  });
  EXPECT_NEAR(least->md_m, 50.0, 0.5);
  EXPECT_NEAR(least->distance_m, 2.5, 0.01);
  EXPECT_NEAR(least->offset_md_m, 40.0, 0.5);  // at the bend, 40 m along the line
  EXPECT_EQ(least->direction, "below");
  const double brute = brute_least_sf(R, L, o);
  EXPECT_LE(least->separation_factor, brute + 1e-9);
  EXPECT_GE(least->separation_factor, brute - 0.01 * std::abs(brute) - 1e-3);
}

/// A random HDD bore: entry 8–16° down, bends of up to 6°/30 m, a station every 9.6 m.
std::vector<BoreStation> random_bore(std::mt19937& g, double length, double inc0, double az0) {
  std::uniform_real_distribution<double> turn(-0.6, 0.6);
  double inc = inc0, az = az0;
  return bore(length, 9.6, [&](double) {
    inc = std::clamp(inc + turn(g), 70.0, 110.0), az += turn(g);
    return std::pair(inc, az);
  });
}

TEST(ClosestApproach, NeverAboveABruteForceSearchOnRandomPairs) {
  std::mt19937 g(20261225);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const SeparationOptions o;
  double worst = -std::numeric_limits<double>::infinity();
  for (int pair = 0; pair < 12; ++pair) {
    const int kind = pair % 4;  // 0 under-crossing, 1 parallel, 2 crossing, 3 sidetrack
    TieOn ref, off;
    ref.station = {0.0, deg2rad(80.0), 0.0, "0"};
    const auto rs = random_bore(g, 80, 80, 0);
    double az = 0;
    if (kind == 0 || kind == 2) {
      az = 60 + 60 * u(g);
      off.position_N = Eigen::Vector3d(40 - 30 * std::cos(deg2rad(az)), -30 * std::sin(deg2rad(az)), kind == 0 ? 6 + 4 * u(g) : 2 * u(g));
      off.station = {0.0, deg2rad(90.0), deg2rad(az), "0"};
    } else if (kind == 1) {
      off.position_N = Eigen::Vector3d(0.0, 2 + 4 * u(g), 0.0);
      off.station = {0.0, deg2rad(80.0), 0.0, "0"};
    } else {
      // Off the reference's own first station, then its own way.
      const WellArcs r = arcs_of(rs, ref);
      off.station = rs[1];
      off.position_N = r.position_N[r.first_station + 1];
    }
    const auto os = kind == 3 ? random_bore(g, 60, rad2deg(off.station.inclination_rad), rad2deg(off.station.azimuth_rad))
                              : random_bore(g, 70, rad2deg(off.station.inclination_rad), kind == 1 ? 0 : az);
    std::vector<BoreStation> shifted = os;
    if (kind == 3)
      for (auto& s : shifted) s.md_m += off.station.md_m;
    const WellArcs R = arcs_of(rs, ref), O = arcs_of(shifted, off);
    const double reported = least_sf(separation(R, O, o)), brute = brute_least_sf(R, O, o);
    EXPECT_LE(reported, brute + 1e-9) << "pair " << pair << " (kind " << kind << ")";
    EXPECT_GE(reported, brute - 0.01 * std::abs(brute) - 1e-3) << "pair " << pair;
    worst = std::max(worst, reported - brute);
  }
  std::printf("the reported least SF less the brute force's: at most %+.2e over 12 pairs\n", worst);
}

}  // namespace
}  // namespace hddcal
