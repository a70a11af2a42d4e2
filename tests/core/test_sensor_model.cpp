// The sensor model's predictions: against noise-free simulations (an independent simulator,
// see simulation.hpp), through the calibration JSON, and the turntable tilt conversion.
#include <gtest/gtest.h>

#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "estimation/estimators.hpp"
#include "hddcal/estimation/paper_calibrator.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "hddcal/estimation/step_prediction.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "hddcal/simulation/random.hpp"
#include "../test_helpers.hpp"

namespace hddcal {
// Round trip over seeded tilts up to 5° per component, the sign of each component included.
TEST(SensorModel, TurntableTiltRoundTrip) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-deg2rad(5.0), deg2rad(5.0));
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector2d tau = draw_vector<2>(u, rng);
    EXPECT_NEAR((turntable_tilt_rad(turntable_axis_deg(tau)) - tau).norm(), 0.0, 1e-12);
  }
  // Small tilts: the axis components are τy and −τx to first order (Θᵀ e_z expanded).
  const Eigen::Vector2d axis = turntable_axis_deg({deg2rad(0.01), deg2rad(0.02)});
  EXPECT_NEAR(axis[0], 0.02, 1e-8);
  EXPECT_NEAR(axis[1], -0.01, 1e-8);
}

// Without noise the fitted model reproduces every reading of the simulated procedure (tilt,
// step errors, pointing and gradient present): predictions equal the readings to 1e-6 of the
// unit, and the expected housing field rotated back by C and shifted by o is the reading.
TEST(SensorModel, PredictionsReproduceNoiseFreeReadings) {
  for (Preset preset : {Preset::Paper, Preset::Random}) {
    SCOPED_TRACE(to_string(preset));
    const Simulation sim = simulate_procedure(test::noise_free(preset, 5));
    MlOptions o;
    o.acc_sigma_mg = 0.3, o.mag_sigma_nT = 10.0;
    const Calibration cal = calibrate_ml(sim.recording, o);
    const auto pred = predict_steps(cal, sim.recording);
    ASSERT_EQ(pred.size(), sim.recording.steps.size());
    for (std::size_t i = 0; i < pred.size(); ++i)
      for (std::size_t k = 0; k < sim.recording.triads.size(); ++k) {
        EXPECT_NEAR((pred[i].reading[k] - sim.recording.steps[i].readings[k]).norm(), 0.0, 1e-6);
        EXPECT_NEAR((cal.triads[k].to_housing(pred[i].reading[k]) - pred[i].field_H[k]).norm(), 0.0, 1e-9);
      }
  }
}

// The calibration JSON keeps what predictions need: the fitted step angles, fields and tilt.
TEST(SensorModel, PredictionsSurviveTheJsonRoundTrip) {
  const Recording rec = read_procedure(test::data("paper-unit.procedure.csv"));
  const Calibration cal = calibrate_ml(rec);
  const Calibration back = calibration_from_json(calibration_to_json(cal, &rec), "round trip");
  ASSERT_TRUE(back.tilt_deg.has_value());
  EXPECT_EQ(back.flags.size(), cal.flags.size());
  const auto a = predict_steps(cal, rec), b = predict_steps(back, rec);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t k = 0; k < rec.triads.size(); ++k) EXPECT_NEAR((a[i].reading[k] - b[i].reading[k]).norm(), 0.0, 1e-6);
}

// The paper's method fits no step angles: predictions are refused with a reason.
TEST(SensorModel, PaperCalibrationHasNoPredictions) {
  const Recording rec = read_procedure(test::data("paper-unit.procedure.csv"));
  EXPECT_THROW(predict_steps(calibrate_paper(rec), rec), ArgumentError);
}

}  // namespace hddcal
