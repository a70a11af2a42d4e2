// Per-axis non-linear terms (issue 14, core/nonlinearity.hpp): the Legendre basis against its
// closed forms, the correction's slope against differences, the JSON round trip and its
// refusals, the pointing vector against the survey's, and the general model's choice by
// cross-validation: linear sensors keep no terms; a simulated non-linear accelerometer gets
// its terms back within their σ.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/nonlinearity.hpp"
#include "hddcal/core/pointing.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/navigation/survey.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace hddcal {
namespace {

// P2 = (3x² − 1)/2, P3 = (5x³ − 3x)/2, P4 = (35x⁴ − 30x² + 3)/8 (Abramowitz & Stegun 22.16);
// derivatives against central differences (h = 1e-6, error ~1e-10); orthogonality to 1 and x
// on [−1, 1] by the midpoint rule (2000 panels, error ~1e-7).
TEST(Nonlinearity, LegendreClosedFormsDerivativesAndOrthogonality) {
  for (double x = -1.0; x <= 1.0; x += 0.125) {
    EXPECT_NEAR(legendre(2, x), (3 * x * x - 1) / 2, 1e-15);
    EXPECT_NEAR(legendre(3, x), (5 * x * x * x - 3 * x) / 2, 1e-15);
    EXPECT_NEAR(legendre(4, x), (35 * std::pow(x, 4) - 30 * x * x + 3) / 8, 1e-15);
    for (int n = 1; n <= 4; ++n) {
      const double h = 1e-6, a = std::clamp(x, -1 + h, 1 - h);
      EXPECT_NEAR(legendre_derivative(n, a), (legendre(n, a + h) - legendre(n, a - h)) / (2 * h), 1e-8) << n << " " << a;
    }
  }
  EXPECT_DOUBLE_EQ(legendre_derivative(3, 1.0), 6.0);    // n(n+1)/2
  EXPECT_DOUBLE_EQ(legendre_derivative(2, -1.0), -3.0);  // (−1)^{n+1} n(n+1)/2
  for (int n = 2; n <= kMaxNonlinearDegree; ++n) {
    double with_1 = 0, with_x = 0;
    const int panels = 2000;
    for (int i = 0; i < panels; ++i) {
      const double x = -1.0 + (i + 0.5) * 2.0 / panels;
      with_1 += legendre(n, x) * 2.0 / panels;
      with_x += x * legendre(n, x) * 2.0 / panels;
    }
    EXPECT_NEAR(with_1, 0.0, 1e-6) << n;
    EXPECT_NEAR(with_x, 0.0, 1e-6) << n;
  }
}

AxisNonlinearity sample_nonlinearity() {
  AxisNonlinearity nl;
  nl.degree = 3;
  nl.scale = 1000.0;
  nl.coefficients[nonlinear_index(0, 2)] = 0.003;
  nl.coefficients[nonlinear_index(1, 3)] = -0.002;
  nl.coefficients[nonlinear_index(2, 2)] = 0.001;
  nl.coefficients[nonlinear_index(2, 3)] = 0.0015;
  nl.sigma[nonlinear_index(0, 2)] = 0.0004;
  return nl;
}

// The correction of one axis is u_i − v_i, its slope the derivative (difference h = 1e-3 mg).
TEST(Nonlinearity, CorrectionAndSlopeMatchTheLinearisedReading) {
  const AxisNonlinearity nl = sample_nonlinearity();
  const Eigen::Vector3d v(400.0, -700.0, 550.0);
  const Eigen::Vector3d u = nl.linearise(v);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(nl.correction(i, v[i]), u[i] - v[i], 1e-12);
    Eigen::Vector3d up = v, down = v;
    up[i] += 1e-3, down[i] -= 1e-3;
    EXPECT_NEAR(nl.slope(i, v[i]), (nl.linearise(up)[i] - nl.linearise(down)[i]) / 2e-3 - 1.0, 1e-8);
  }
  // The x axis: 0.003 · 1000 · P2(0.4) = 3 · (3 · 0.16 − 1)/2 = −0.78 mg.
  EXPECT_NEAR(u[0] - v[0], -0.78, 1e-12);
}

// The correction of a small change near a reading (the coil amplitude on the Earth's field) is
// the derivative of to_housing there: central differences of ±1 nT agree to 1e-9 relative;
// without a non-linearity it is the correction matrix.
TEST(Nonlinearity, DifferentialCorrectionIsTheDerivativeOfToHousing) {
  TriadCalibration t;
  t.triad = {"mag1", TriadKind::Magnetometer};
  t.angles_rad = {0.01, -0.02, 0.03};
  t.offset = {300.0, -200.0, 50.0};
  EXPECT_NEAR((t.differential_correction({1, 2, 3}) - t.correction_matrix()).norm(), 0.0, 0.0);
  AxisNonlinearity nl = sample_nonlinearity();
  nl.scale = 48000.0;
  t.nonlinearity = nl;
  const Eigen::Vector3d m(20000.0, -30000.0, 35000.0);
  const Eigen::Matrix3d D = t.differential_correction(m);
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(j);
    const Eigen::Vector3d fd = (t.to_housing(m + e) - t.to_housing(m - e)) / 2.0;
    EXPECT_NEAR((D.col(j) - fd).norm(), 0.0, 1e-9 * D.col(j).norm()) << j;
  }
}

// The calibration JSON keeps the non-linearity (to 1e-15) and refuses a broken one, naming
// where.
TEST(Nonlinearity, JsonRoundTripAndRefusals) {
  Calibration cal;
  TriadCalibration t;
  t.triad = {"acc", TriadKind::Accelerometer};
  t.nonlinearity = sample_nonlinearity();
  cal.triads.push_back(t);
  t.triad = {"mag1", TriadKind::Magnetometer};
  t.nonlinearity.reset();
  cal.triads.push_back(t);
  const std::string json = calibration_to_json(cal);
  const Calibration back = calibration_from_json(json, "c.json");
  ASSERT_TRUE(back.triads[0].nonlinearity);
  EXPECT_FALSE(back.triads[1].nonlinearity);
  const AxisNonlinearity& b = *back.triads[0].nonlinearity;
  EXPECT_EQ(b.degree, 3);
  EXPECT_DOUBLE_EQ(b.scale, 1000.0);
  for (int i = 0; i < kNonlinearTerms; ++i) {
    EXPECT_NEAR(b.coefficients[static_cast<std::size_t>(i)], t.nonlinearity ? 0 : sample_nonlinearity().coefficients[static_cast<std::size_t>(i)], 1e-15);
    EXPECT_NEAR(b.sigma[static_cast<std::size_t>(i)], sample_nonlinearity().sigma[static_cast<std::size_t>(i)], 1e-15);
  }
  const Eigen::Vector3d m(410.0, -690.0, 560.0);
  EXPECT_NEAR((back.triads[0].to_housing(m) - cal.triads[0].to_housing(m)).norm(), 0.0, 1e-12);
  auto refused = [&](const std::string& from, const std::string& to, const std::string& where) {
    std::string bad = json;
    const auto at = bad.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    bad.replace(at, from.size(), to);
    try {
      calibration_from_json(bad, "c.json");
      ADD_FAILURE() << "accepted " << to;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  };
  refused("\"degree\": 3", "\"degree\": 7", "sensors.acc.nonlinearity.degree");
  refused("\"degree\": 3", "\"degree\": 2", "coefficients[1][1]");  // a P3 term beyond degree 2
  refused("\"scale\": 1000.0", "\"scale\": -1.0", "sensors.acc.nonlinearity.scale");
  refused("0.003", "0.3", "coefficients[0][0]");
}

// The pointing vector from the two fields is the survey's [cos P cos A, cos P sin A, −sin P]
// (to 1e-12) over seeded random orientations.
TEST(Pointing, MatchesTheSurveysOrientation) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.1, 3.1), p(-1.4, 1.4);
  const Eigen::Vector3d g_N(0, 0, 1000), b_N(20000, 0, 44000);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d C = housing_from_nav(u(rng), p(rng), u(rng));
    const Orientation o = orientation_from(C * g_N, C * b_N);
    const Eigen::Vector3d x(std::cos(o.pitch) * std::cos(o.azimuth), std::cos(o.pitch) * std::sin(o.azimuth),
                            -std::sin(o.pitch));
    EXPECT_NEAR((pointing_in_nav(C * g_N, C * b_N) - x).norm(), 0.0, 1e-12);
  }
  EXPECT_DOUBLE_EQ(pointing_spread_deg({Eigen::Vector3d::UnitX()}), 0.0);
}

SimulationSpec scatter_unit(std::uint64_t seed) {
  SimulationSpec s = simulation_preset("random", seed);
  s.seed = seed;
  s.gravity_rel_sigma = 0.0;
  s.step_error_deg = 2.0;
  return s;
}

// Thirty linear units (0.3 mg, 10 nT): cross-validation gives no triad a term.
TEST(Nonlinearity, LinearSensorsKeepNoTerms) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const Simulation sim = simulate_scatter_procedure(scatter_unit(seed), ScatterSpec{});
    const Calibration cal = calibrate_ml(sim.recording);
    for (const auto& t : cal.triads) EXPECT_FALSE(t.nonlinearity) << "seed " << seed << " " << t.triad.name;
  }
}

// Beyond 100 shots the search is not run (its cost, docs/model.md): no terms, and a flag says so.
TEST(Nonlinearity, LargeRecordingsAreNotSearchedAndSaySo) {
  ScatterSpec procedure;
  procedure.static_shots = 100;
  const Simulation sim = simulate_scatter_procedure(scatter_unit(1), procedure);
  const Calibration cal = calibrate_ml(sim.recording);
  for (const auto& t : cal.triads) EXPECT_FALSE(t.nonlinearity);
  EXPECT_TRUE(std::any_of(cal.flags.begin(), cal.flags.end(), [](const QualityFlag& f) { return f.code == "nonlinear_not_checked"; }));
  const Calibration small = calibrate_ml(simulate_scatter_procedure(scatter_unit(1), ScatterSpec{}).recording);
  EXPECT_FALSE(std::any_of(small.flags.begin(), small.flags.end(),
                           [](const QualityFlag& f) { return f.code == "nonlinear_not_checked"; }));
}

// An accelerometer 0.3 % non-linear per axis (P2 and P3, 3 mg at full scale against 0.3 mg of
// noise): the terms are chosen for it and not for the magnetometers, the fitted correction is
// the distortion's inverse (c = −d within 3σ + 2·10⁻⁴ for the second-order remainder d²n²),
// and the roll groups' pointing spread falls below the linear fit's.
TEST(Nonlinearity, NonlinearAccelerometerIsFoundAndInverted) {
  int found = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SimulationSpec spec = scatter_unit(seed);
    auto& d = spec.triads[0].nonlinearity;
    d[nonlinear_index(0, 2)] = 0.003, d[nonlinear_index(1, 2)] = -0.003, d[nonlinear_index(2, 2)] = 0.002;
    d[nonlinear_index(0, 3)] = -0.002, d[nonlinear_index(1, 3)] = 0.002, d[nonlinear_index(2, 3)] = 0.003;
    ScatterSpec procedure;
    procedure.static_shots = 16;
    const Simulation sim = simulate_scatter_procedure(spec, procedure);
    const Calibration cal = calibrate_ml(sim.recording);
    for (std::size_t k = 1; k < cal.triads.size(); ++k) EXPECT_FALSE(cal.triads[k].nonlinearity) << seed;
    if (!cal.triads[0].nonlinearity) continue;
    ++found;
    const AxisNonlinearity& nl = *cal.triads[0].nonlinearity;
    EXPECT_GE(nl.degree, 3) << seed;
    for (int axis = 0; axis < 3; ++axis)
      for (int n = 2; n <= 3; ++n) {
        const auto i = static_cast<std::size_t>(nonlinear_index(axis, n));
        EXPECT_NEAR(nl.coefficients[i], -d[i], 3 * nl.sigma[i] + 2e-4) << "seed " << seed << " axis " << axis << " P" << n;
      }
    MlOptions linear;
    linear.nonlinear_auto = false;
    const Calibration lin = calibrate_ml(sim.recording, linear);
    std::vector<std::vector<Eigen::Vector3d>> readings;
    std::vector<std::string> group;
    for (const auto& s : sim.recording.steps) readings.push_back(s.readings), group.push_back(s.rotation == StepKind::Roll ? s.group : "");
    auto mean_spread = [&](const Calibration& c) {
      double sum = 0;
      const auto spread = pointing_spread(sim.recording.triads, readings, group, &c);
      for (const auto& g : spread) sum += g.spread_deg;
      return sum / static_cast<double>(spread.size());
    };
    EXPECT_LT(mean_spread(cal), mean_spread(lin)) << seed;
  }
  EXPECT_EQ(found, 5);
}

}  // namespace
}  // namespace hddcal
