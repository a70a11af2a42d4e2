// Survey σ: the readings' noise and the calibration's covariance propagated into azimuth,
// inclination and toolface, checked by Monte Carlo (coverage of the stated σ) and on the
// shared survey stations (independent simulator).
#include "hddcal/navigation/survey/survey_uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hddcal/core/rotation.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/survey/survey.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "../../test_helpers.hpp"

using namespace hddcal;
using test::fraction_within;
using test::rms;

namespace {

struct ZScores {
  std::vector<double> azimuth, inclination, toolface;
};

void add(ZScores& z, const Orientation& estimated, const Eigen::Vector3d& truth_rad, const SurveySigma& s) {
  z.azimuth.push_back(wrap_pi(estimated.azimuth - truth_rad[0]) / s.azimuth);
  // The drilling inclination is 90° + pitch (formats.md), so its error is the pitch's.
  z.inclination.push_back(wrap_pi(estimated.inclination() - (0.5 * kPi + truth_rad[1])) / s.inclination);
  z.toolface.push_back(wrap_pi(estimated.roll - truth_rad[2]) / s.toolface);
}


}  // namespace

// 50 units, each calibrated from its own simulated procedure (ml, with covariance), then 10
// stations each at random poses (any azimuth, pitch ±15°, any roll) with the procedure's
// noise: 500 stations. For σ to be honest, error/σ must have RMS 0.9–1.1 and |error| ≤ 2σ in
// 93–97 % of the stations (Gaussian: 1 and 95.4 %; the binomial 1σ of 500 draws is 0.9 %).
TEST(SurveyUncertainty, MonteCarloCoverage) {
  ZScores z;
  for (std::uint64_t unit = 0; unit < 50; ++unit) {
    const auto [spec, cal, triads] = test::calibrated_random_unit(100 + unit);
    TrackingSimSpec ts;
    ts.epochs = 10;
    ts.seed = 1000 + unit;
    const std::vector<double> noise{spec.acc_noise_mg, spec.mag_noise_nT, spec.mag_noise_nT};
    for (const TrackingEpoch& e : simulate_tracking(spec, ts)) {
      const SurveyStation st = survey_station(triads, e.earth, &cal);
      add(z, st.orientation, e.pose_rad, survey_sigma(triads, e.earth, &cal, noise));
    }
  }
  ASSERT_EQ(z.azimuth.size(), 500u);
  for (const auto* v : {&z.azimuth, &z.inclination, &z.toolface})
    std::printf("RMS of error/σ %.3f, within 2σ %.1f %%\n", rms(*v), 100 * fraction_within(*v, 2.0));
  for (const auto* v : {&z.azimuth, &z.inclination, &z.toolface}) {
    EXPECT_GE(rms(*v), 0.9);
    EXPECT_LE(rms(*v), 1.1);
    EXPECT_GE(fraction_within(*v, 2.0), 0.93);
    EXPECT_LE(fraction_within(*v, 2.0), 0.97);
  }
}

// The shared stations (20 poses, noise 0.3 mg and 8 nT, paper-unit.stations.truth.json), with
// the ml calibration of the shared procedure and its estimated noise: for 20 draws, RMS of
// error/σ within 0.6–1.4 (its sampling 1σ is ~0.16) and at most 3 beyond 2σ (P ≈ 0.08).
TEST(SurveyUncertainty, SharedStations) {
  const Calibration cal = calibrate(read_procedure(test::data("paper-unit.procedure.csv")));
  const SensorLog log = read_sensor_log(test::data("paper-unit.stations.csv"));
  const auto truth = test::read_json("paper-unit.stations.truth.json").at("stations");
  const std::vector<double> noise = survey_noise(log.triads, &cal);
  ZScores z;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const auto& t = truth.at(i);
    const Eigen::Vector3d pose(deg2rad(t.at("azimuth_deg").get<double>()), deg2rad(t.at("pitch_deg").get<double>()),
                               deg2rad(t.at("roll_deg").get<double>()));
    const auto& readings = log.rows[i].readings;
    add(z, survey_station(log.triads, readings, &cal).orientation, pose, survey_sigma(log.triads, readings, &cal, noise));
  }
  ASSERT_EQ(z.azimuth.size(), 20u);
  for (const auto* v : {&z.azimuth, &z.inclination, &z.toolface}) {
    EXPECT_GE(rms(*v), 0.6);
    EXPECT_LE(rms(*v), 1.4);
    EXPECT_GE(fraction_within(*v, 2.0), 17.0 / 20.0);
  }
}

// Without the calibration's covariance only the noise counts, and σ shrinks accordingly; σ
// grows in proportion to the noise (first order: σ(2n) = 2 σ(n) to 1e-6).
TEST(SurveyUncertainty, ScalesWithTheNoise) {
  const Calibration cal = calibrate(read_procedure(test::data("paper-unit.procedure.csv")));
  Calibration no_cov = cal;
  for (auto& t : no_cov.triads) t.covariance.reset();
  const SensorLog log = read_sensor_log(test::data("paper-unit.stations.csv"));
  const auto& r = log.rows.front().readings;
  const SurveySigma a = survey_sigma(log.triads, r, &no_cov, {0.3, 8.0, 8.0});
  const SurveySigma b = survey_sigma(log.triads, r, &no_cov, {0.6, 16.0, 16.0});
  const SurveySigma with_cal = survey_sigma(log.triads, r, &cal, {0.3, 8.0, 8.0});
  EXPECT_NEAR(b.azimuth, 2 * a.azimuth, 1e-6 * a.azimuth);
  EXPECT_NEAR(b.toolface, 2 * a.toolface, 1e-6 * a.toolface);
  EXPECT_GT(with_cal.azimuth, a.azimuth);
}
