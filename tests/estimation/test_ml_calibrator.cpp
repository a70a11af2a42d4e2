// The ml estimator against the shared examples' truth (an independent simulator), noise-free
// simulations, and the recordings that cannot determine it.
#include "estimation/estimators.hpp"

#include <gtest/gtest.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "../test_helpers.hpp"

using namespace hddcal;

// Goal: ml within 0.02° of the truth for every angle of both shared examples.
class SharedExample : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedExample, MlWithinTwoHundredthsOfADegree) {
  const Recording rec = read_procedure(test::data(GetParam() + ".procedure.csv"));
  const auto truth = test::read_json(GetParam() + ".truth.json");
  const Calibration cal = calibrate_ml(rec);
  test::expect_angles(cal, truth, 0.02);
  // Offsets: within 3 mg and 15 nT (σ ≈ 0.2 mg and 5 nT; the recording drifts by ~3 nT).
  for (const auto& t : cal.triads) {
    const auto& o = truth.at(t.triad.name).at("offset");
    const double tol = t.triad.kind == TriadKind::Accelerometer ? 3.0 : 15.0;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(t.offset[a], o.at(a).get<double>(), tol) << t.triad.name;
  }
  // Gravity and the turntable tilt (the truth's axis components, deg).
  EXPECT_NEAR((*cal.triad("acc").field_W)[2], truth.at("g_mg").get<double>(), 0.5);
  ASSERT_TRUE(cal.tilt_deg.has_value());
  EXPECT_NEAR((*cal.tilt_deg)[0], truth.at("tilt_deg").at(0).get<double>(), 0.01);
  EXPECT_NEAR((*cal.tilt_deg)[1], truth.at("tilt_deg").at(1).get<double>(), 0.01);
  // The reported σ is in the range the noise implies (0.3 mg, 8 nT over 24 + 24 steps).
  for (const auto& t : cal.triads)
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(rad2deg(t.sigma_rad().value()[a]), 0.001);
      EXPECT_LT(rad2deg(t.sigma_rad().value()[a]), 0.01);
    }
}

INSTANTIATE_TEST_SUITE_P(Examples, SharedExample, ::testing::Values("paper-unit", "unit-b"));

// Noise-free simulations with every other imperfection: the truth to 1e-6°.
TEST(MlCalibrator, NoiseFreeRecoversTruthExactly) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    for (Preset preset : {Preset::Paper, Preset::Random}) {
      SCOPED_TRACE(std::string(to_string(preset)) + " seed " + std::to_string(seed));
      SimulationSpec spec = test::noise_free(preset, seed);
      spec.blank_angles = seed == 2;
      const Simulation sim = simulate_procedure(spec);
      test::expect_angles(calibrate_ml(sim.recording), spec, 1e-6);
    }
  }
}

TEST(MlCalibrator, NoiseEstimatesMatchTheSimulatedNoise) {
  SimulationSpec spec = simulation_preset(Preset::Paper, 11);
  spec.seed = 11;
  spec.acc_noise_mg = 0.5;
  spec.mag_noise_nT = 5.0;
  const Calibration cal = calibrate_ml(simulate_procedure(spec).recording);
  // 144 residuals per triad: the σ estimate is good to about ±10 % (3σ of its spread).
  EXPECT_NEAR(cal.triad("acc").noise_sigma, 0.5, 0.05 * 3);
  EXPECT_NEAR(cal.triad("mag1").noise_sigma, 5.0, 0.5 * 3);
}

// Recordings that cannot determine the parameters: an error that names what is missing.
namespace {
Recording standard() {
  SimulationSpec s = simulation_preset(Preset::Paper, 5);
  s.seed = 5;
  return simulate_procedure(s).recording;
}
std::string observability_message(const Recording& rec) {
  try {
    calibrate_ml(rec);
  } catch (const ObservabilityError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ObservabilityError";
  return "";
}
Recording keep(const Recording& rec, StepKind r, const std::function<bool(const Step&)>& keep_step) {
  Recording out = rec;
  out.steps.clear();
  for (const auto& s : rec.steps)
    if (s.rotation != r || keep_step(s)) out.steps.push_back(s);
  return out;
}
}  // namespace

TEST(MlCalibrator, MissingRotationIsNamed) {
  const auto msg = observability_message(keep(standard(), StepKind::Azimuth, [](const Step&) { return false; }));
  EXPECT_NE(msg.find("no azimuth rotation"), std::string::npos) << msg;
  const auto msg2 = observability_message(keep(standard(), StepKind::Roll, [](const Step&) { return false; }));
  EXPECT_NE(msg2.find("no roll rotation"), std::string::npos) << msg2;
}

TEST(MlCalibrator, HalfATurnIsRefused) {
  const auto msg = observability_message(keep(standard(), StepKind::Roll, [](const Step& s) { return s.index < 12; }));
  EXPECT_NE(msg.find("roll rotation covers only about"), std::string::npos) << msg;
}

TEST(MlCalibrator, TooFewStepsAreRefused) {
  const auto msg = observability_message(keep(standard(), StepKind::Azimuth, [](const Step& s) { return s.index % 6 == 0; }));
  EXPECT_NE(msg.find("azimuth rotation has only 4 steps"), std::string::npos) << msg;
}

// The rank check itself: with the azimuth turn reduced to one position nothing fixes the
// accelerometer's roll against the roll step angles.
TEST(MlCalibrator, SingularInformationNamesTheParameters) {
  const Recording rec = keep(standard(), StepKind::Azimuth, [](const Step& s) { return s.index == 0; });
  MlOptions o;
  o.coverage.min_steps = 1;
  o.coverage.max_gap_deg = 360.0;
  try {
    calibrate_ml(rec, o);
    FAIL() << "no ObservabilityError";
  } catch (const ObservabilityError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot determine"), std::string::npos) << e.what();
  }
}

namespace hddcal {
// One roll step of the paper's procedure displaced by 2° (the housing pitched, as when
// bumped or not settled): the same angles as without it within 2σ, and that step named with
// its weight. The step's own angle is free, so only the pitch shows: 35 mg of gravity, ≈ 100σ.
TEST(MlCalibrator, DisplacedStepIsNamedAndDoesNotPullTheFit) {
  SimulationSpec spec = simulation_preset(Preset::Paper, 8);
  spec.seed = 8;
  SimulationSpec bumped = spec;
  bumped.bumped_step = 5;
  const Calibration clean = calibrate_ml(simulate_procedure(spec).recording);
  const Calibration cal = calibrate_ml(simulate_procedure(bumped).recording);
  EXPECT_EQ(cal.model, Model::Rotations);
  for (std::size_t k = 0; k < clean.triads.size(); ++k)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(cal.triads[k].angles_rad[a], clean.triads[k].angles_rad[a], 2 * clean.triads[k].sigma_rad().value()[a])
          << clean.triads[k].triad.name << " angle " << a;
  int named = 0;
  for (const auto& f : cal.flags)
    if (f.code == FlagCode::OutlierStep) {
      EXPECT_NE(f.message.find("roll step 5"), std::string::npos) << f.message;
      ++named;
    }
  EXPECT_EQ(named, 1);
  ASSERT_EQ(cal.step_fits.size(), cal.triads.empty() ? 0u : simulate_procedure(bumped).recording.steps.size());
  EXPECT_LT(cal.step_fits[5].weight, 0.1);
  EXPECT_EQ(cal.step_fits[4].weight, 1.0);
  // The noise estimate leaves the outlier out: the accelerometer's σ stays near 0.3 mg.
  EXPECT_NEAR(cal.triad("acc").noise_sigma, spec.acc_noise_mg, 0.1);
}
}  // namespace hddcal
