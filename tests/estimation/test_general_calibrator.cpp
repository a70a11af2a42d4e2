// The general model against the independent simulator's scatter + roll-group
// procedure: exact recovery without noise, a 200-run Monte Carlo against the reported σ, a
// displaced step, and the ellipsoid fit that starts it.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>

#include "hddcal/estimation/ellipsoid_fit.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "estimation/estimators.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "hddcal/simulation/random.hpp"
#include "../test_helpers.hpp"

namespace hddcal {
namespace {

SimulationSpec unit(std::uint64_t seed, bool noise) {
  SimulationSpec s = simulation_preset(Preset::Random, seed);
  s.seed = seed;
  s.gravity_rel_sigma = 0.0;  // g = 1000 mg exactly: it sets the accelerometer's scale
  s.step_error_deg = 2.0;
  if (!noise) s.acc_noise_mg = s.mag_noise_nT = 0.0;
  return s;
}

/// Estimated − true for every parameter the general model determines, with its σ, by name.
struct Compared {
  std::string name;
  double error, sigma;
};

std::vector<Compared> compare(const Calibration& cal, const Simulation& sim, const SimulationSpec& spec) {
  std::vector<Compared> out;
  const auto& acc = sim.truth.parameters.angles[0];
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    const TriadCalibration& t = cal.triads[k];
    const std::string& n = t.triad.name;
    Eigen::Vector3d truth = sim.truth.parameters.angles[k];
    truth[2] -= acc[2];  // roll relative to the accelerometer (no azimuth turn)
    const Eigen::Vector3d s = t.sigma_rad().value();
    for (int a = 0; a < 3; ++a) {
      if (k == 0 && a == 2) continue;  // ε_acc ≡ 0 by definition
      out.push_back({n + " angle " + std::to_string(a), wrap_pi(t.angles_rad[a] - truth[a]), s[a]});
    }
    for (int a = 0; a < 3; ++a)
      out.push_back({n + " offset " + std::to_string(a), t.offset[a] - spec.triads[k].offset[a],
                     std::sqrt(t.covariance.value()(3 + a, 3 + a))});
    // K: the magnetometers' relative to their x sensitivity (its gauge).
    Eigen::Matrix3d K = sim.truth.scalar_K[k];
    if (t.triad.kind == TriadKind::Magnetometer) K /= K(0, 0);
    const int rows[6] = {0, 1, 1, 2, 2, 2}, cols[6] = {0, 0, 1, 0, 1, 2};
    for (int i = (t.triad.kind == TriadKind::Magnetometer ? 1 : 0); i < 6; ++i)
      out.push_back({n + " K" + std::to_string(i), (*t.scalar_K)(rows[i], cols[i]) - K(rows[i], cols[i]),
                     (*t.scalar_sigma)[i]});
  }
  return out;
}

}  // namespace

// A general ellipsoid from readings of a constant field: offset and K recovered exactly.
TEST(EllipsoidFit, RecoversScalarMatrixWithoutNoise) {
  Eigen::Matrix3d K;
  K << 1.01, 0, 0, 0.004, 0.995, 0, -0.006, 0.003, 1.007;
  const Eigen::Vector3d o(120.0, -340.0, 55.0);
  std::vector<Eigen::Vector3d> m;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int i = 0; i < 30; ++i) m.push_back(K * (draw_vector<3>(N, rng).normalized() * 48000.0) + o);
  const EllipsoidFit f = fit_ellipsoid(m, 48000.0);
  EXPECT_NEAR((f.offset - o).norm(), 0.0, 1e-6);
  EXPECT_NEAR((f.K - K).norm(), 0.0, 1e-9);
  EXPECT_LT(f.rms, 1e-6);
  // Without a radius: K(0,0) = 1, the rest relative to it.
  EXPECT_NEAR((fit_ellipsoid(m, 0.0).K - K / K(0, 0)).norm(), 0.0, 1e-9);
  // Readings on two great circles (the paper's two turns) do not determine an ellipsoid.
  std::vector<Eigen::Vector3d> circles;
  for (int i = 0; i < 24; ++i) {
    const double a = 2 * kPi * i / 24;
    circles.emplace_back(0.0, std::cos(a), std::sin(a));
    circles.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  EXPECT_THROW(fit_ellipsoid(circles, 1.0), ObservabilityError);
  EXPECT_NEAR((fit_sphere(circles, 1.0).offset).norm(), 0.0, 1e-12);
}

// Without noise every determined parameter is the truth (scale errors ±1 %, non-orthogonality
// ±0.5°, offsets, misalignments ±3°, step errors 2°, gradient present).
TEST(GeneralCalibrator, NoiseFreeRecoversEverything) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(seed);
    const SimulationSpec spec = unit(seed, false);
    const Simulation sim = simulate_scatter_procedure(spec, ScatterSpec{});
    MlOptions o;
    o.acc_sigma_mg = 0.3, o.mag_sigma_nT = 10.0;
    const Calibration cal = calibrate_ml(sim.recording, o);
    EXPECT_EQ(cal.model, Model::General);
    EXPECT_EQ(cal.roll_reference, RollReference::Accelerometer);
    ASSERT_EQ(compare(cal, sim, spec).size(), 33u);  // acc 2 + 3 + 6, each magnetometer 3 + 3 + 5
    for (const auto& c : compare(cal, sim, spec)) EXPECT_NEAR(c.error, 0.0, c.name.find("offset") != std::string::npos ? 1e-5 : 1e-8) << c.name;
  }
}

// 200 noisy runs (0.3 mg, 10 nT): every determined parameter within 3σ of the truth in at
// least 98 % of the runs (Gaussian: 99.7 %), and the RMS of error/σ within 0.8–1.25 for each
// parameter: the reported σ are honest. The model is the linear one these units have (the
// search for terms is left out: it gives linear units none, Nonlinearity.LinearSensorsKeepNoTerms,
// and would be most of this test's cost, ~80 fits per run).
TEST(GeneralCalibrator, MonteCarloWithinReportedSigma) {
  std::map<std::string, std::pair<double, int>> z2;
  std::map<std::string, int> beyond3;
  const int runs = 200;
  for (int r = 0; r < runs; ++r) {
    const SimulationSpec spec = unit(1000 + static_cast<std::uint64_t>(r), true);
    const Simulation sim = simulate_scatter_procedure(spec, ScatterSpec{});
    MlOptions o;
    o.acc_sigma_mg = spec.acc_noise_mg, o.mag_sigma_nT = spec.mag_noise_nT;
    o.nonlinear_auto = false;
    const Calibration cal = calibrate_ml(sim.recording, o);
    for (const auto& c : compare(cal, sim, spec)) {
      const double z = c.error / c.sigma;
      z2[c.name].first += z * z, z2[c.name].second += 1;
      beyond3[c.name] += std::abs(z) > 3.0;
    }
  }
  for (const auto& [name, v] : z2) {
    const double rms = std::sqrt(v.first / v.second);
    if (std::getenv("HDDCAL_PRINT_MC")) std::printf("%-22s rms z %.3f, beyond 3σ %d\n", name.c_str(), rms, beyond3[name]);
    EXPECT_GT(rms, 0.8) << name;
    EXPECT_LT(rms, 1.25) << name;
    EXPECT_LE(beyond3[name], runs / 50) << name;
  }
}

// One roll shot displaced by 2° (the housing pitched: bumped, or not settled): the same angles
// as without it within 2σ, and that shot named with its weight.
TEST(GeneralCalibrator, DisplacedStepIsNamedAndDoesNotPullTheFit) {
  const SimulationSpec spec = unit(21, true);
  SimulationSpec bumped_spec = spec;
  bumped_spec.bumped_step = 3;  // group A, step 3
  const Calibration clean = calibrate_ml(simulate_scatter_procedure(spec, ScatterSpec{}).recording);
  const Calibration bumped = calibrate_ml(simulate_scatter_procedure(bumped_spec, ScatterSpec{}).recording);
  for (std::size_t k = 0; k < clean.triads.size(); ++k)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(bumped.triads[k].angles_rad[a], clean.triads[k].angles_rad[a], 2 * clean.triads[k].sigma_rad().value()[a] + 1e-12)
          << clean.triads[k].triad.name << " angle " << a;
  int named = 0;
  for (const auto& f : bumped.flags)
    if (f.code == FlagCode::OutlierStep) {
      EXPECT_NE(f.message.find("roll A step 3"), std::string::npos) << f.message;
      EXPECT_NE(f.message.find("weight"), std::string::npos);
      ++named;
    }
  EXPECT_EQ(named, 1);
  for (const auto& f : clean.flags) EXPECT_NE(f.code, FlagCode::OutlierStep) << f.message;
}

// The JSON says what the recording determines and what is fixed, and round-trips K.
TEST(GeneralCalibrator, ObservabilityReportAndJson) {
  const Simulation sim = simulate_scatter_procedure(unit(4, true), ScatterSpec{});
  const Calibration cal = calibrate_ml(sim.recording);
  const auto j = nlohmann::json::parse(calibration_to_json(cal, &sim.recording));
  EXPECT_EQ(j["roll_reference"], "accelerometer");
  bool fixed_roll = false, determined_mag_roll = false;
  for (const auto& o : j["observability"]) {
    if (o["parameter"] == "acc misalignment (roll)") fixed_roll = o["status"] == "fixed";
    if (o["parameter"] == "mag1 misalignment (roll)") determined_mag_roll = o["status"] == "determined";
  }
  EXPECT_TRUE(fixed_roll);
  EXPECT_TRUE(determined_mag_roll);
  const Calibration back = calibration_from_json(calibration_to_json(cal, &sim.recording), "round trip");
  EXPECT_NEAR((*back.triads[1].scalar_K - *cal.triads[1].scalar_K).norm(), 0.0, 1e-12);
  const Eigen::Vector3d m = sim.recording.steps[0].readings[1];
  EXPECT_NEAR((back.triads[1].to_housing(m) - cal.triads[1].to_housing(m)).norm(), 0.0, 1e-6);
}

// The general model with an azimuth turn (the paper's procedure plus three static shots,
// scalar off): the roll reference is the housing again, and the angles are those of the
// rotations model on the same turns within 1σ.
TEST(GeneralCalibrator, WithAnAzimuthTurnMatchesTheRotationsModel) {
  const Recording rec = read_procedure(test::data("paper-unit.procedure.csv"));
  Recording more = rec;
  const auto roll = rec.steps_of(StepKind::Roll);
  for (int i = 0; i < 3; ++i) {
    Step s = rec.steps[roll[static_cast<std::size_t>(5 * i)]];
    s.rotation = StepKind::Static, s.group = "", s.index = i, s.nominal_deg.reset();
    more.steps.push_back(s);
  }
  more.sort_steps();
  MlOptions o;
  o.scalar = ScalarMode::Off;
  const Calibration general = calibrate_ml(more, o), rotations = calibrate_ml(rec);
  EXPECT_EQ(general.model, Model::General);
  EXPECT_EQ(general.roll_reference, RollReference::Housing);
  ASSERT_TRUE(general.tilt_deg.has_value());
  for (std::size_t k = 0; k < rec.triads.size(); ++k)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(general.triads[k].angles_rad[a], rotations.triads[k].angles_rad[a], rotations.triads[k].sigma_rad().value()[a])
          << rec.triads[k].name << " angle " << a;
  // And the shared truth (tests/data/paper-unit.truth.json) within the ml tolerance of 0.02°.
  test::expect_angles(general, test::read_json("paper-unit.truth.json"), 0.02);
}

// A triad whose axes lie 5° from orthogonal (beyond 3°) is flagged and named; the usual ±0.5°
// of the simulated units is not.
TEST(GeneralCalibrator, FlagsAFewDegreesOfNonOrthogonality) {
  const SimulationSpec spec = unit(4, false);
  ScatterSpec sc;
  const auto flagged = [](const Calibration& c) {
    return std::count_if(c.flags.begin(), c.flags.end(),
                         [](const QualityFlag& f) { return f.code == FlagCode::LargeNonOrthogonality; });
  };
  EXPECT_EQ(flagged(calibrate_ml(simulate_scatter_procedure(spec, sc).recording)), 0);
  sc.non_orthogonality_deg = 6.0;  // each pair uniform within ±6°: some beyond 3°
  const Simulation sim = simulate_scatter_procedure(spec, sc);
  int beyond = 0;
  for (const auto& K : sim.truth.scalar_K) {
    TriadCalibration t;
    t.scalar_K = K;
    beyond += t.non_orthogonality_deg().cwiseAbs().maxCoeff() > 3.0;
  }
  ASSERT_GT(beyond, 0);
  const Calibration cal = calibrate_ml(sim.recording);
  EXPECT_EQ(flagged(cal), beyond);
}

}  // namespace hddcal
