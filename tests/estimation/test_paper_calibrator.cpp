// The paper's method against the shared examples and ideal noise-free simulations.
#include "hddcal/estimation/paper_calibrator.hpp"

#include <gtest/gtest.h>

#include "hddcal/io/io.hpp"
#include "estimation/estimators.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "../test_helpers.hpp"

using namespace hddcal;

// Goal: the paper's criteria within 0.2° on both shared examples (its own claim is
// 0.2°, Zikmund & Včelák, section 2).
TEST(PaperCalibrator, SharedExamplesWithinTwoTenthsOfADegree) {
  for (const std::string name : {"paper-unit", "unit-b"}) {
    SCOPED_TRACE(name);
    const Calibration cal = calibrate_paper(read_procedure(test::data(name + ".procedure.csv")));
    test::expect_angles(cal, test::read_json(name + ".truth.json"), 0.2);
  }
}

// The paper's assumptions hold exactly (axis West, vertical turntable, homogeneous steady field,
// equal steps, no noise; offsets stay): exact recovery. Equal steps matter because its
// "x offset zero" criterion of the azimuth turn is a mean over the steps.
TEST(PaperCalibrator, NoiseFreeIdealRecoversTruthExactly) {
  for (std::uint64_t seed : {1u, 2u}) {
    for (Preset preset : {Preset::Paper, Preset::Random}) {
      SCOPED_TRACE(std::string(to_string(preset)) + " seed " + std::to_string(seed));
      SimulationSpec s = simulation_preset(preset, seed);
      s.seed = seed;
      s.acc_noise_mg = s.mag_noise_nT = s.tilt_deg = s.pointing_nT = s.gradient_nT = s.step_error_deg = 0.0;
      test::expect_angles(calibrate_paper(simulate_procedure(s).recording), s, 1e-6);
    }
  }
}

// Its known weakness: the roll criterion assumes zero x field (the axis exactly West). With
// 200 nT of x field (0.24° of pointing in a 48,000 nT field) the paper's angles are off by a
// large fraction of that, while ml, which fits the field, recovers the truth exactly.
TEST(PaperCalibrator, PointingErrorBiasesOnlyThePaper) {
  SimulationSpec s = simulation_preset(Preset::Paper, 4);
  s.seed = 4;
  s.acc_noise_mg = s.mag_noise_nT = s.tilt_deg = s.gradient_nT = s.step_error_deg = 0.0;
  s.pointing_nT = 0.0;
  s.field_W_nT[0] = 200.0;
  const Recording rec = simulate_procedure(s).recording;
  const Calibration paper = calibrate_paper(rec);
  const Calibration ml = calibrate_ml(rec);
  double worst_paper = 0.0, worst_ml = 0.0;
  for (std::size_t k = 1; k < 3; ++k)
    for (int a = 0; a < 3; ++a) {
      worst_paper = std::max(worst_paper, std::abs(rad2deg(paper.triads[k].angles_rad[a]) - s.triads[k].misalignment_deg[a]));
      worst_ml = std::max(worst_ml, std::abs(rad2deg(ml.triads[k].angles_rad[a]) - s.triads[k].misalignment_deg[a]));
    }
  const double pointing_deg = rad2deg(200.0 / 20000.0 * 20000.0 / 48332.2);  // x field / |h|
  EXPECT_GT(worst_paper, 0.25 * pointing_deg);
  EXPECT_LT(worst_ml, 1e-6);
}
