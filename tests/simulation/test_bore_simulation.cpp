// The crossing simulator against its design in closed form: the level run at the
// depth, the exit at the surface after the horizontal length, the tangents' lengths, the
// drilling inclination 90° + pitch; minimum curvature through noise-free stations on the arcs
// reproduces the design; impossible designs are refused.
#include "hddcal/simulation/bore_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"

using namespace hddcal;

TEST(BoreSimulation, DesignInClosedForm) {
  BoreSpec s;  // 1000 m East, 15 m deep, entry 12°, exit 10°, bends of 300 m
  const double a = deg2rad(12.0), b = deg2rad(10.0), R = 300.0;
  const double te = (15.0 - R * (1 - std::cos(a))) / std::sin(a);  // 40.6 m (tests/data/hdd)
  EXPECT_NEAR(te, 40.6, 0.05);
  const BoreTruthStation bend_end = bore_design_at(s, te + R * a);
  EXPECT_NEAR(bend_end.position_N.z(), 15.0, 1e-9);
  EXPECT_NEAR(bend_end.inclination_deg, 90.0, 1e-9);
  EXPECT_NEAR(bend_end.position_N.y(), te * std::cos(a) + R * std::sin(a), 1e-9);
  const BoreTruthStation exit = bore_design_at(s, bore_design_length(s));
  EXPECT_NEAR(exit.position_N.z(), 0.0, 1e-9);
  EXPECT_NEAR(exit.position_N.y(), 1000.0, 1e-9);
  EXPECT_NEAR(exit.position_N.x(), 0.0, 1e-9);
  EXPECT_NEAR(exit.inclination_deg, 100.0, 1e-9);
  // The exit tangent: its last tx m climb by tx sin b to the surface.
  const double tx = (15.0 - R * (1 - std::cos(b))) / std::sin(b);
  const BoreTruthStation up = bore_design_at(s, bore_design_length(s) - tx);
  EXPECT_NEAR(up.position_N.z(), tx * std::sin(b), 1e-9);
  EXPECT_NEAR(up.inclination_deg, 100.0, 1e-9);
  const BoreTruthStation entry = bore_design_at(s, 0.0);
  EXPECT_NEAR(entry.inclination_deg, 78.0, 1e-12);
  EXPECT_NEAR(entry.pitch_deg, -12.0, 1e-12);
  EXPECT_EQ(entry.position_N, Eigen::Vector3d::Zero());
}

TEST(BoreSimulation, MinimumCurvatureThroughTheStationsIsTheDesign) {
  // Heading 45° magnetic, declination 4°: the true azimuth 49°. Stations every 9.6 m; minimum
  // curvature is exact on an arc and on a tangent; a course that straddles a tangent and an arc
  // is off by less than the sag of its chord, L²/(8R) = 3.8 cm, and four junctions add up.
  BoreSpec s;
  s.heading_deg = 45.0, s.declination_deg = 4.0, s.depth_m = 27.0;
  SimulationSpec unit = simulation_preset(Preset::Aligned, 1);
  unit.acc_noise_mg = unit.mag_noise_nT = 0.0;
  const SimulatedBore sim = simulate_bore(unit, s);
  std::vector<BoreStation> st{{0.0, deg2rad(sim.entry.inclination_deg), deg2rad(sim.entry.azimuth_true_deg), ""}};
  for (const auto& t : sim.stations) {
    st.push_back({t.md_m, deg2rad(t.inclination_deg), deg2rad(t.azimuth_true_deg), ""});
    EXPECT_NEAR(t.inclination_deg, 90.0 + t.pitch_deg, 1e-12);
    EXPECT_NEAR(t.azimuth_true_deg, 49.0, 1e-12);
  }
  const auto p = minimum_curvature(st);
  for (std::size_t k = 1; k < st.size(); ++k)
    EXPECT_LT((p[k] - sim.stations[k - 1].position_N).norm(), 4 * 9.6 * 9.6 / (8 * 300.0)) << sim.stations[k - 1].md_m;
  EXPECT_NEAR(sim.stations.back().position_N.z(), 0.0, 1e-9);
  // A csv row per station: the header and one line each.
  EXPECT_EQ(static_cast<std::size_t>(std::count(sim.stations_csv.begin(), sim.stations_csv.end(), '\n')),
            sim.stations.size() + 1);
}

TEST(BoreSimulation, ImpossibleDesignsAreRefused) {
  BoreSpec deep_bend;
  deep_bend.radius_m = 3000.0;  // drops 65 m in the bend: not within 15 m
  EXPECT_THROW(deep_bend.validate(), ArgumentError);
  BoreSpec short_run;
  short_run.length_m = 100.0;
  EXPECT_THROW(short_run.validate(), ArgumentError);
  BoreSpec steep;
  steep.entry_deg = 75.0;
  EXPECT_THROW(steep.validate(), ArgumentError);
  BoreSpec fine;
  EXPECT_NO_THROW(fine.validate());
}
