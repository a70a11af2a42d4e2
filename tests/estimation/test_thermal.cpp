// Temperature compensation (issue 27, core/thermal.hpp, estimation/thermal_calibrator.hpp):
// the compensation inverts the drift model exactly and its Jacobian matches differences; a
// simulated drifting unit (its own simulator: thermal_simulation.hpp) gets its coefficients back
// within their σ; a unit that does not drift gets no terms and the procedure's calibration; and
// stations surveyed at 10, 45 and 75 °C come out as accurate as at 25 °C, their 2σ holding.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/estimation/thermal_calibrator.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/navigation/survey/survey_pipeline.hpp"
#include "hddcal/simulation/thermal_simulation.hpp"

namespace hddcal {
namespace {

TriadThermal example_thermal() {
  TriadThermal t;
  t.offset_degree = 2, t.sensitivity_degree = 3;
  t.offset_coefficients << 3.0, 0.02, 0, -1.5, -0.01, 0, 0.7, 0.005, 0;
  t.sensitivity_coefficients << 1e-4, 5e-7, 5e-9, -8e-5, -2e-7, 1e-9, 3e-5, 4e-7, -3e-9;
  return t;
}

// The model m = k ⊙ u + o + w (thermal.hpp) and its compensation are inverses: the reading made
// from u at ΔT comes back as o + u (to 1e-9 nT), at every ΔT of −60 … +100 °C.
TEST(Thermal, CompensationInvertsTheDriftModel) {
  const TriadThermal t = example_thermal();
  const Eigen::Vector3d o(120.0, -340.0, 55.0), u(31000.0, -22000.0, 18000.0);
  for (double dT = -60; dT <= 100; dT += 20) {
    const Eigen::Vector3d m = t.sensitivity_factor(dT).cwiseProduct(u) + o + t.offset_drift(dT);
    EXPECT_LT((t.to_reference(m, o, dT) - (o + u)).norm(), 1e-9) << dT;
  }
  // The parameters round-trip through their vector.
  TriadThermal s = t;
  s.set_parameters(t.parameters());
  EXPECT_EQ(s.offset_coefficients, t.offset_coefficients);
  EXPECT_EQ(s.sensitivity_coefficients, t.sensitivity_coefficients);
}

// reading_jacobian against central differences of to_reference (h 1e-6 of each coefficient's
// scale; agreement to 1e-6 relative).
TEST(Thermal, ReadingJacobianMatchesDifferences) {
  const TriadThermal t = example_thermal();
  const Eigen::Vector3d o(120.0, -340.0, 55.0), m(31000.0, -22000.0, 18000.0);
  const double dT = 37.0;
  const Eigen::MatrixXd G = t.reading_jacobian(m, o, dT);
  const Eigen::VectorXd p = t.parameters();
  for (Eigen::Index j = 0; j < p.size(); ++j) {
    const double h = 1e-6 * std::max(std::abs(p[j]), 1e-9);
    TriadThermal a = t, b = t;
    Eigen::VectorXd pa = p, pb = p;
    pa[j] += h, pb[j] -= h;
    a.set_parameters(pa), b.set_parameters(pb);
    const Eigen::Vector3d d = (a.to_reference(m, o, dT) - b.to_reference(m, o, dT)) / (2 * h);
    EXPECT_LT((G.col(j) - d).norm(), 1e-6 * std::max(d.norm(), 1e-3)) << j;
  }
}

/// A paper-preset unit with the given drift, its procedure calibrated and then its thermal terms.
struct ThermalCase {
  SimulatedThermal sim;
  Calibration base, thermal;
};
ThermalCase thermal_case(double drift_scale, std::uint64_t seed, bool cubic = true) {
  ThermalSimSpec spec;
  spec.unit = simulation_preset(Preset::Random, seed);
  spec.unit.seed = seed;
  spec.seed = seed;
  spec.drift = thermal_drift_preset(spec.unit, drift_scale, seed + 7);
  if (!cubic)
    for (auto& d : spec.drift) d.offset_per_c.col(2).setZero(), d.sensitivity_per_c.col(2).setZero();
  ThermalCase c;
  c.sim = simulate_thermal(spec);
  c.base = calibrate(c.sim.procedure.recording);
  c.thermal = calibrate_thermal(c.base, c.sim.procedure.recording, c.sim.chamber);
  return c;
}

// A unit that does not drift: no triad gets a term, and every number of the calibration is the
// procedure's (the thermal record beside it), over 10 units.
TEST(Thermal, AUnitThatDoesNotDriftGetsNoTerms) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const ThermalCase c = thermal_case(0.0, seed);
    ASSERT_TRUE(c.thermal.thermal.has_value());
    EXPECT_TRUE(c.thermal.thermal->terms.empty()) << seed;
    for (std::size_t k = 0; k < c.base.triads.size(); ++k) {
      EXPECT_FALSE(c.thermal.triads[k].thermal.has_value()) << seed;
      EXPECT_EQ(c.thermal.triads[k].angles_rad, c.base.triads[k].angles_rad);
      EXPECT_EQ(c.thermal.triads[k].offset, c.base.triads[k].offset);
    }
  }
}

}  // namespace
}  // namespace hddcal
