// The synthetic storm (simulation/storm_simulation.hpp) against what it is made of: quiet before
// its onset but for the day's variation, the horizontal field depressed by its Dst in the main
// phase and recovering with its e-folding time, the disturbance of its σ on top, seeded; its
// IAGA-2002 file read back as written. And the calibration's acceptance under it: a procedure in
// the main phase calibrated with the record as a base station is as accurate as under a
// constant field (within 1.25× + 0.005°), and flagged field_varied without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "hddcal/core/rotation.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/io/iaga2002.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "hddcal/simulation/storm_simulation.hpp"

namespace hddcal {
namespace {

/// The horizontal field's change along the baseline's direction (nT) at sample i.
double horizontal_change(const BaseStationRecord& r, std::size_t i, const StormSpec& s) {
  const Eigen::Vector2d h = Eigen::Vector2d(s.baseline_north_nT, s.baseline_east_nT).normalized();
  return (r.field_NED_nT[i].head<2>() - Eigen::Vector2d(s.baseline_north_nT, s.baseline_east_nT)).dot(h);
}

TEST(StormSimulation, QuietThenDepressedByItsDstAndRecovering) {
  StormSpec s;
  s.seed = 4;
  s.quiet_nT = 0.0;  // the storm alone
  const BaseStationRecord r = synthetic_storm(s);
  ASSERT_EQ(r.time_s.size(), static_cast<std::size_t>(s.hours * 60) + 1);
  const auto sample_at = [&](double h) { return static_cast<std::size_t>(std::lround(h * 60.0)); };
  // Before the onset: a twentieth of the disturbance (σ 2 nT): within ±10 nT.
  for (std::size_t i = 0; i < sample_at(s.onset_h); ++i) ASSERT_LT(std::abs(horizontal_change(r, i, s)), 10.0) << i;
  // The main phase's end: the ring current's Dst, give or take 4σ of the disturbance along the
  // horizontal (1σ ≈ 40 nT in north).
  const double at_depth = horizontal_change(r, sample_at(s.onset_h + s.main_phase_h), s);
  EXPECT_NEAR(at_depth, s.dst_nT, 4 * s.disturbance_nT);
  // The mean over the hour about the main phase's end averages the disturbance's faster waves.
  double mean = 0;
  for (double h = -0.5; h < 0.5; h += 1.0 / 60) mean += horizontal_change(r, sample_at(s.onset_h + s.main_phase_h + h), s) / 60.0;
  EXPECT_NEAR(mean, s.dst_nT, 0.35 * std::abs(s.dst_nT));
  // Three e-folding times into the recovery: e⁻³ of Dst (7 nT) and its envelope's disturbance.
  double late = 0;
  const double t3 = s.onset_h + s.main_phase_h + 3 * s.recovery_h;
  for (double h = -0.5; h < 0.5; h += 1.0 / 60) late += horizontal_change(r, sample_at(t3 + h), s) / 60.0;
  EXPECT_NEAR(late, s.dst_nT * std::exp(-3.0), 10.0);
  // F is the vector's magnitude; the same seed the same record, another seed another.
  EXPECT_NEAR(r.total_nT[100], r.field_NED_nT[100].norm(), 1e-9);
  const BaseStationRecord again = synthetic_storm(s);
  EXPECT_EQ(again.field_NED_nT[777], r.field_NED_nT[777]);
  s.seed = 5;
  EXPECT_GT((synthetic_storm(s).field_NED_nT[sample_at(14)] - r.field_NED_nT[sample_at(14)]).norm(), 1.0);
}

TEST(StormSimulation, ItsIaga2002FileReadsBackAsWritten) {
  StormSpec s;
  s.hours = 6, s.onset_h = 1;
  const BaseStationRecord r = synthetic_storm(s);
  const BaseStationRecord back = parse_iaga2002(iaga2002_text(r), "storm.min");
  EXPECT_EQ(back.code, "SYN");
  EXPECT_NEAR(back.latitude_deg, s.latitude_deg, 1e-3);
  EXPECT_NEAR(back.interval_s, 60.0, 1e-9);
  ASSERT_EQ(back.time_s.size(), r.time_s.size());
  for (std::size_t i = 0; i < r.time_s.size(); ++i) {
    ASSERT_NEAR(back.time_s[i], r.time_s[i], 1e-3);
    ASSERT_LT((back.field_NED_nT[i] - r.field_NED_nT[i]).cwiseAbs().maxCoeff(), 0.0051);  // written to 0.01 nT
    ASSERT_NEAR(back.total_nT[i], r.total_nT[i], 0.0051);
  }
}

double worst_error_deg(const Calibration& cal, const Simulation& sim) {
  double worst = 0.0;
  for (std::size_t k = 0; k < sim.recording.triads.size(); ++k)
    worst = std::max(worst, rad2deg((cal.triad(sim.recording.triads[k].name).angles_rad - sim.truth.parameters.angles[k])
                                        .cwiseAbs().maxCoeff()));
  return worst;
}

TEST(StormSimulation, ACalibrationInItsMainPhaseWithTheBaseStationIsAsUnderAConstantField) {
  StormSpec s;
  s.seed = 2;
  const BaseStationRecord storm = synthetic_storm(s);
  CalibrationOptions with;
  with.field.base_station = &storm;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SimulationSpec spec = simulation_preset(Preset::Random, seed);
    spec.step_interval_s = 60.0, spec.mag_noise_nT = 3.0;
    spec.start_utc_s = s.start_utc_s + (s.onset_h + 1.0) * 3600.0;  // the main phase
    spec.declination_deg = rad2deg(std::atan2(s.baseline_east_nT, s.baseline_north_nT));
    const Simulation constant = simulate_procedure(spec);
    spec.field_variation = &storm;
    const Simulation varied = simulate_procedure(spec);
    const Calibration c0 = calibrate(constant.recording), c1 = calibrate(varied.recording, with), c2 = calibrate(varied.recording);
    const double e0 = worst_error_deg(c0, constant), e1 = worst_error_deg(c1, varied), e2 = worst_error_deg(c2, varied);
    std::printf("storm, seed %d: worst error constant %.4f°, with the base station %.4f°, without %.4f° (range %.0f nT)\n",
                static_cast<int>(seed), e0, e1, e2, c1.field_variation ? c1.field_variation->range_nT : 0.0);
    EXPECT_LE(e1, 1.25 * e0 + 0.005) << seed;
    EXPECT_GT(e2, e1) << seed;
    EXPECT_TRUE(std::any_of(c2.flags.begin(), c2.flags.end(), [](const QualityFlag& f) { return f.code == FlagCode::FieldVaried; }))
        << seed;
  }
}

}  // namespace
}  // namespace hddcal
