// Non-linear terms (core/nonlinearity.hpp): the Legendre basis against its closed
// forms, the correction and its Jacobian against closed forms and differences, the JSON round
// trip and its refusals, the pointing vector against the survey's, and the general model's
// choice by cross-validation: linear sensors keep no terms; a simulated non-linear
// accelerometer gets its terms back within their σ, Legendre or cross-coupling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/nonlinearity.hpp"
#include "hddcal/core/pointing.hpp"
#include "hddcal/core/rotation.hpp"
#include "estimation/estimators.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/navigation/survey/survey.hpp"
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
  nl.shape.degree = 3;
  nl.scale = 1000.0;
  nl.coefficients[nonlinear_index(0, 2)] = 0.003;
  nl.coefficients[nonlinear_index(1, 3)] = -0.002;
  nl.coefficients[nonlinear_index(2, 2)] = 0.001;
  nl.coefficients[nonlinear_index(2, 3)] = 0.0015;
  nl.sigma[nonlinear_index(0, 2)] = 0.0004;
  return nl;
}

/// The sample with a cross-coupling of each axis with the next (x·y, y·z, z·x).
AxisNonlinearity sample_cross_coupled() {
  AxisNonlinearity nl = sample_nonlinearity();
  nl.shape.cross = 1;
  nl.coefficients[cross_index(0)] = 0.002;
  nl.coefficients[cross_index(1)] = -0.001;
  nl.coefficients[cross_index(2)] = 0.0005;
  nl.sigma[cross_index(1)] = 0.0002;
  return nl;
}

// Without a cross-coupling the correction of one axis is u_i − v_i; with one, the Jacobian is
// the derivative of u (central differences, h = 1e-3 mg; error ~1e-10) and the x axis adds
// s e_x x_x x_y to its Legendre part.
TEST(Nonlinearity, CorrectionAndJacobianMatchTheLinearisedReading) {
  const Eigen::Vector3d v(400.0, -700.0, 550.0);
  const AxisNonlinearity legendre_only = sample_nonlinearity();
  const Eigen::Vector3d u = legendre_only.linearise(v);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(legendre_only.correction(i, v[i]), u[i] - v[i], 1e-12);
  // The x axis: 0.003 · 1000 · P2(0.4) = 3 · (3 · 0.16 − 1)/2 = −0.78 mg.
  EXPECT_NEAR(u[0] - v[0], -0.78, 1e-12);
  const AxisNonlinearity nl = sample_cross_coupled();
  // −0.78 mg + 1000 · 0.002 · 0.4 · (−0.7) = −0.78 − 0.56 mg; z: P2, P3 and 1000 · 0.0005 · 0.55 · 0.4.
  EXPECT_NEAR(nl.linearise(v)[0] - v[0], -1.34, 1e-12);
  EXPECT_NEAR(nl.linearise(v)[2] - v[2], nl.correction(2, v[2]) + 0.11, 1e-12);
  for (const AxisNonlinearity& a : {legendre_only, nl}) {
    const Eigen::Matrix3d J = a.jacobian(v);
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d h = 1e-3 * Eigen::Vector3d::Unit(j);
      EXPECT_NEAR((J.col(j) - (a.linearise(v + h) - a.linearise(v - h)) / 2e-3).norm(), 0.0, 1e-8) << j;
    }
  }
  EXPECT_NEAR(nl.jacobian(v)(0, 1), 0.002 * 0.4, 1e-15);  // ∂u_x/∂v_y = e_x x_x
  EXPECT_DOUBLE_EQ(legendre_only.jacobian(v)(0, 1), 0.0);
}

// The shapes' text ("D", "D+xy", "D+xz") reads back what it writes, and anything else is
// refused.
TEST(Nonlinearity, ShapeTextRoundTripAndRefusals) {
  for (int d = 1; d <= kMaxNonlinearDegree; ++d)
    for (int c = 0; c <= 2; ++c) {
      const NonlinearShape s{d, c};
      EXPECT_EQ(parse_nonlinear_shape(to_string(s)), s) << to_string(s);
    }
  EXPECT_EQ(to_string(NonlinearShape{4, 1}), "4+xy");
  EXPECT_EQ(to_string(NonlinearShape{1, 2}), "1+xz");
  for (const char* bad : {"", "0", "5", "4+", "4+yx", "4xy", "+xy", "12", "4+xy+xz"})
    EXPECT_THROW(parse_nonlinear_shape(bad), ArgumentError) << bad;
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
  AxisNonlinearity nl = sample_cross_coupled();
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

// The calibration JSON keeps the non-linearity, cross-coupling included (to 1e-15), and
// refuses a broken one, naming where.
TEST(Nonlinearity, JsonRoundTripAndRefusals) {
  Calibration cal;
  TriadCalibration t;
  t.triad = {"acc", TriadKind::Accelerometer};
  t.nonlinearity = sample_cross_coupled();
  cal.triads.push_back(t);
  t.triad = {"mag1", TriadKind::Magnetometer};
  t.nonlinearity.reset();
  cal.triads.push_back(t);
  const std::string json = calibration_to_json(cal);
  const Calibration back = calibration_from_json(json, "c.json");
  ASSERT_TRUE(back.triads[0].nonlinearity);
  EXPECT_FALSE(back.triads[1].nonlinearity);
  const AxisNonlinearity& b = *back.triads[0].nonlinearity;
  EXPECT_EQ(b.shape, (NonlinearShape{3, 1}));
  EXPECT_DOUBLE_EQ(b.scale, 1000.0);
  for (int i = 0; i < kNonlinearTerms; ++i) {
    EXPECT_NEAR(b.coefficients[static_cast<std::size_t>(i)], sample_cross_coupled().coefficients[static_cast<std::size_t>(i)], 1e-15);
    EXPECT_NEAR(b.sigma[static_cast<std::size_t>(i)], sample_cross_coupled().sigma[static_cast<std::size_t>(i)], 1e-15);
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
  {  // partners x, z, x: not one of the two cyclic arrangements
    std::string bad = json;
    const auto y = bad.find("\"y\"", bad.find("\"partner\""));
    ASSERT_NE(y, std::string::npos);
    bad.replace(y, 3, "\"x\"");
    try {
      calibration_from_json(bad, "c.json");
      ADD_FAILURE() << "accepted partners x, z, x";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("sensors.acc.nonlinearity.cross_coupling.partner"), std::string::npos) << e.what();
    }
  }
  refused("0.0005", "-0.5", "cross_coupling.coefficients[2]");
  // Degree 1 without a cross-coupling is no non-linearity at all.
  std::string legendre_free = calibration_to_json(cal);
  const auto cc = legendre_free.find(",\n        \"cross_coupling\"");
  ASSERT_NE(cc, std::string::npos);
  legendre_free.erase(cc, legendre_free.find('}', cc) + 1 - cc);
  const auto deg = legendre_free.find("\"degree\": 3");
  ASSERT_NE(deg, std::string::npos);
  legendre_free.replace(deg, 11, "\"degree\": 1");
  for (const char* term : {"0.003", "-0.002", "0.001", "0.0015"}) {
    const auto at = legendre_free.find(term);
    ASSERT_NE(at, std::string::npos) << term;
    legendre_free.replace(at, std::string(term).size(), "0.0");
  }
  try {
    calibration_from_json(legendre_free, "c.json");
    ADD_FAILURE() << "accepted a non-linearity without terms";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs a degree from 2 or a cross_coupling"), std::string::npos) << e.what();
  }
}

// The pointing vector from the two fields is the survey's [cos P cos A, cos P sin A, −sin P]
// (to 1e-12) over seeded random orientations.
TEST(Pointing, MatchesTheSurveysOrientation) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.1, 3.1), p(-1.4, 1.4);
  const Eigen::Vector3d g_N(0, 0, 1000), b_N(20000, 0, 44000);
  for (int i = 0; i < 200; ++i) {
    const double roll = u(rng), pitch = p(rng), azimuth = u(rng);  // drawn in this order
    const Eigen::Matrix3d C = housing_from_nav(azimuth, pitch, roll);
    const Orientation o = orientation_from(C * g_N, C * b_N);
    const Eigen::Vector3d x(std::cos(o.pitch) * std::cos(o.azimuth), std::cos(o.pitch) * std::sin(o.azimuth),
                            -std::sin(o.pitch));
    EXPECT_NEAR((pointing_in_nav(C * g_N, C * b_N) - x).norm(), 0.0, 1e-12);
  }
  EXPECT_DOUBLE_EQ(pointing_spread_deg({Eigen::Vector3d::UnitX()}), 0.0);
}

SimulationSpec scatter_unit(std::uint64_t seed) {
  SimulationSpec s = simulation_preset(Preset::Random, seed);
  s.seed = seed;
  s.gravity_rel_sigma = 0.0;
  s.step_error_deg = 2.0;
  return s;
}

/// The mean pointing spread (deg) of the roll groups of `rec` under `cal`, as the survey
/// measures it (navigation/survey/survey.hpp's pointing_spread).
double mean_group_spread(const Recording& rec, const Calibration& cal) {
  std::vector<std::vector<Eigen::Vector3d>> readings;
  std::vector<std::string> group;
  for (const auto& s : rec.steps) readings.push_back(s.readings), group.push_back(s.rotation == StepKind::Roll ? s.group : "");
  double sum = 0;
  const auto spread = pointing_spread(rec.triads, readings, group, &cal);
  for (const auto& g : spread) sum += g.spread_deg;
  return sum / static_cast<double>(spread.size());
}

bool has_flag(const Calibration& cal, FlagCode code) {
  return std::any_of(cal.flags.begin(), cal.flags.end(), [&](const QualityFlag& f) { return f.code == code; });
}

// Ten linear units (0.3 mg, 10 nT): cross-validation gives no triad a term, and no static
// shots an offset of their own.
TEST(Nonlinearity, LinearSensorsKeepNoTerms) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Simulation sim = simulate_scatter_procedure(scatter_unit(seed), ScatterSpec{});
    const Calibration cal = calibrate_ml(sim.recording);
    for (const auto& t : cal.triads) EXPECT_FALSE(t.nonlinearity) << "seed " << seed << " " << t.triad.name;
    EXPECT_FALSE(has_flag(cal, FlagCode::StaticOffsetApart)) << "seed " << seed;
  }
}

// A field that turns with the unit in the static shots only (a magnetised fixture: 600 nT on
// mag1's z axis, 60σ of its noise, added to the static shots' readings): cross-validation gives
// mag1's static shots an offset of their own, found within 100 nT of the 600 nT put in, and
// the roll groups' pointing spread falls below that of the fit without it (nonlinear_auto off).
TEST(Nonlinearity, StaticShotsOffsetOfTheirOwnIsFound) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    ScatterSpec procedure;
    procedure.static_shots = 16;
    Simulation sim = simulate_scatter_procedure(scatter_unit(seed), procedure);
    const std::size_t mag = sim.recording.magnetometers().front();
    for (auto& s : sim.recording.steps)
      if (s.rotation == StepKind::Static) s.readings[mag].z() += 600.0;
    const Calibration cal = calibrate_ml(sim.recording);
    ASSERT_TRUE(has_flag(cal, FlagCode::StaticOffsetApart)) << "seed " << seed;
    const auto flag = std::find_if(cal.flags.begin(), cal.flags.end(),
                                   [](const QualityFlag& f) { return f.code == FlagCode::StaticOffsetApart; });
    EXPECT_EQ(flag->message.rfind(sim.recording.triads[mag].name + ":", 0), 0u) << flag->message;
    MlOptions plain;
    plain.nonlinear_auto = false;
    const Calibration without = calibrate_ml(sim.recording, plain);
    EXPECT_LT(mean_group_spread(sim.recording, cal), mean_group_spread(sim.recording, without)) << "seed " << seed;
    // The static shots' offset apart from the turns', as the calibration reports it.
    const TriadCalibration& t = cal.triads[mag];
    ASSERT_TRUE(t.static_offset) << seed;
    const Eigen::Vector3d d = *t.static_offset - t.offset;
    EXPECT_NEAR(d[0], 0.0, 100.0) << seed;
    EXPECT_NEAR(d[1], 0.0, 100.0) << seed;
    EXPECT_NEAR(d[2], 600.0, 100.0) << seed;
    for (std::size_t k = 0; k < cal.triads.size(); ++k)
      if (k != mag) {
        EXPECT_FALSE(cal.triads[k].static_offset) << seed << " " << cal.triads[k].triad.name;
      }
  }
}

// The search runs at any size: with 300 static shots (the folds start from the whole
// recording's fit) a linear unit keeps no terms and the flag of older versions is not raised,
// while an accelerometer with P2 and a cross-coupling (the simulator's d, ±0.003 and ±0.004 of
// the field) gets them, with c ≈ −d to first order (core/nonlinearity.hpp) within 4σ + 10 %.
TEST(Nonlinearity, LargeRecordingsAreSearchedToo) {
  ScatterSpec procedure;
  procedure.static_shots = 300;
  const Calibration linear = calibrate_ml(simulate_scatter_procedure(scatter_unit(1), procedure).recording);
  for (const auto& t : linear.triads) EXPECT_FALSE(t.nonlinearity) << t.triad.name;
  EXPECT_FALSE(std::any_of(linear.flags.begin(), linear.flags.end(),
                           [](const QualityFlag& f) { return f.code == FlagCode::NonlinearNotChecked; }));
  SimulationSpec spec = scatter_unit(1);
  auto& d = spec.triads[0].nonlinearity;
  for (int axis = 0; axis < 3; ++axis) {
    d[static_cast<std::size_t>(nonlinear_index(axis, 2))] = axis == 1 ? -0.003 : 0.003;
    d[static_cast<std::size_t>(cross_index(axis))] = axis == 1 ? -0.004 : 0.004;
  }
  spec.triads[0].nonlinearity_cross = 1;
  const Calibration cal = calibrate_ml(simulate_scatter_procedure(spec, procedure).recording);
  ASSERT_TRUE(cal.triads[0].nonlinearity.has_value());
  const AxisNonlinearity& nl = *cal.triads[0].nonlinearity;
  EXPECT_GE(nl.shape.degree, 2);
  EXPECT_EQ(nl.shape.cross, 1);
  for (int axis = 0; axis < 3; ++axis)
    for (int i : {nonlinear_index(axis, 2), cross_index(axis)}) {
      const auto q = static_cast<std::size_t>(i);
      EXPECT_NEAR(nl.coefficients[q], -d[q], 4 * nl.sigma[q] + 0.1 * std::abs(d[q])) << axis << " " << i;
    }
}

/// A scatter unit of `seed` with 16 static shots whose accelerometer's readings carry the
/// distortion `d` (core/nonlinearity.hpp's order; cross-coupling partners `cross`).
Simulation distorted_accelerometer(std::uint64_t seed, const std::array<double, kNonlinearTerms>& d, int cross) {
  SimulationSpec spec = scatter_unit(seed);
  spec.triads[0].nonlinearity = d;
  spec.triads[0].nonlinearity_cross = cross;
  ScatterSpec procedure;
  procedure.static_shots = 16;
  return simulate_scatter_procedure(spec, procedure);
}

// An accelerometer 0.3 % non-linear per axis (P2 and P3, 3 mg at full scale against 0.3 mg of
// noise): the terms are chosen for it and not for the magnetometers, the fitted correction is
// the distortion's inverse (c = −d within 3σ + 2·10⁻⁴ for the second-order remainder d²n²),
// and the roll groups' pointing spread falls below the linear fit's.
TEST(Nonlinearity, NonlinearAccelerometerIsFoundAndInverted) {
  int found = 0;
  std::array<double, kNonlinearTerms> d{};
  d[nonlinear_index(0, 2)] = 0.003, d[nonlinear_index(1, 2)] = -0.003, d[nonlinear_index(2, 2)] = 0.002;
  d[nonlinear_index(0, 3)] = -0.002, d[nonlinear_index(1, 3)] = 0.002, d[nonlinear_index(2, 3)] = 0.003;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Simulation sim = distorted_accelerometer(seed, d, 0);
    const Calibration cal = calibrate_ml(sim.recording);
    for (std::size_t k = 1; k < cal.triads.size(); ++k) EXPECT_FALSE(cal.triads[k].nonlinearity) << seed;
    if (!cal.triads[0].nonlinearity) continue;
    ++found;
    const AxisNonlinearity& nl = *cal.triads[0].nonlinearity;
    EXPECT_GE(nl.shape.degree, 3) << seed;
    for (int axis = 0; axis < 3; ++axis)
      for (int n = 2; n <= 3; ++n) {
        const auto i = static_cast<std::size_t>(nonlinear_index(axis, n));
        EXPECT_NEAR(nl.coefficients[i], -d[i], 3 * nl.sigma[i] + 2e-4) << "seed " << seed << " axis " << axis << " P" << n;
      }
    MlOptions linear;
    linear.nonlinear_auto = false;
    const Calibration lin = calibrate_ml(sim.recording, linear);
    EXPECT_LT(mean_group_spread(sim.recording, cal), mean_group_spread(sim.recording, lin)) << seed;
  }
  EXPECT_EQ(found, 5);
}

// An accelerometer with P2 (0.2–0.3 %) and a cross-coupling of each axis with the next
// (u_i += s d_i^× x_i x_{i+1}, 0.3–0.4 %: up to 2 mg against 0.3 mg of noise), the kind IEEE Std
// 1293's K_ip describes, in 10 simulated units (a seeded sample of the 20 this was measured on):
// cross-validation never gives the magnetometers a term, nor the accelerometer the other
// arrangement of partners; it finds the cross-coupling in at least 7 (measured: 9 of these 10,
// 15 of 20; the others get Legendre terms alone or none: 24 + 16 shots at 0.3 mg do not always
// show it clearly enough), and the fitted coefficients are the distortion's inverse (e = −d^×
// within 4σ + 2·10⁻⁴, the second-order remainder: the largest measured deviation 3.5σ).
TEST(Nonlinearity, CrossCoupledAccelerometerIsFoundAndInverted) {
  int found = 0;
  std::array<double, kNonlinearTerms> d{};
  d[nonlinear_index(0, 2)] = 0.003, d[nonlinear_index(1, 2)] = -0.003, d[nonlinear_index(2, 2)] = 0.002;
  d[cross_index(0)] = 0.004, d[cross_index(1)] = -0.004, d[cross_index(2)] = 0.003;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Simulation sim = distorted_accelerometer(seed, d, 1);
    const Calibration cal = calibrate_ml(sim.recording);
    for (std::size_t k = 1; k < cal.triads.size(); ++k) EXPECT_FALSE(cal.triads[k].nonlinearity) << seed;
    if (!cal.triads[0].nonlinearity || cal.triads[0].nonlinearity->shape.cross == 0) continue;
    ++found;
    const AxisNonlinearity& nl = *cal.triads[0].nonlinearity;
    EXPECT_EQ(nl.shape.cross, 1) << seed;
    for (int axis = 0; axis < 3; ++axis) {
      const auto i = static_cast<std::size_t>(cross_index(axis));
      EXPECT_NEAR(nl.coefficients[i], -d[i], 4 * nl.sigma[i] + 2e-4) << "seed " << seed << " axis " << axis;
    }
  }
  EXPECT_GE(found, 7);
}

}  // namespace
}  // namespace hddcal
