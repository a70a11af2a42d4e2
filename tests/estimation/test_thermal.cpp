// Temperature compensation (core/thermal.hpp, estimation/thermal_calibrator.hpp):
// the compensation inverts the drift model exactly and its Jacobian matches differences; a
// simulated drifting unit (its own simulator: thermal_simulation.hpp) gets its coefficients back
// within their σ; a unit that does not drift gets no terms and the procedure's calibration; and
// stations surveyed at 10, 45 and 75 °C come out as accurate as at 25 °C, their 2σ holding.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/estimation/thermal_calibrator.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/io/procedure_reader.hpp"
#include "hddcal/navigation/survey/survey_pipeline.hpp"
#include "hddcal/navigation/tracking/tracking_pipeline.hpp"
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

// The coefficients' coverage over 15 drifting units whose truth is at most quadratic (the cubic
// terms zero): each coefficient of a chosen degree ≥ the truth's lies within 2σ of the truth in
// 88–99.5 % of the cases (95 % expected), and every triad is found to drift.
TEST(Thermal, CoefficientsWithinTheirSigma) {
  int inside = 0, tested = 0, chosen = 0;
  for (std::uint64_t seed = 1; seed <= 15; ++seed) {
    const ThermalCase c = thermal_case(1.0, seed, false);
    ThermalSimSpec unit_spec;
    unit_spec.unit = simulation_preset(Preset::Random, seed);
    const std::vector<TriadDrift> truth = thermal_drift_preset(unit_spec.unit, 1.0, seed + 7);
    for (std::size_t k = 0; k < c.thermal.triads.size(); ++k) {
      const auto& th = c.thermal.triads[k].thermal;
      ASSERT_TRUE(th.has_value()) << seed << " " << k;
      const Eigen::VectorXd sigma = th->covariance.diagonal().cwiseSqrt();
      int j = 0;
      for (int q = 0; q < 2; ++q) {
        const int degree = q == 0 ? th->offset_degree : th->sensitivity_degree;
        const Eigen::Matrix3d& est = q == 0 ? th->offset_coefficients : th->sensitivity_coefficients;
        const Eigen::Matrix3d& tru = q == 0 ? truth[k].offset_per_c : truth[k].sensitivity_per_c;
        chosen += degree == 2;
        for (int i = 0; i < 3; ++i)
          for (int n = 1; n <= degree; ++n, ++j) {
            if (degree < 2) continue;  // a quadratic truth fitted with a line: biased by design
            ++tested;
            inside += std::abs(est(i, n - 1) - tru(i, n - 1)) <= 2 * sigma[j];
          }
      }
    }
  }
  const double coverage = static_cast<double>(inside) / tested;
  RecordProperty("coverage", std::to_string(coverage));
  EXPECT_GT(tested, 300) << "most quantities get their quadratic term (" << chosen << " of 90)";
  EXPECT_GE(coverage, 0.88) << inside << " of " << tested;
  EXPECT_LE(coverage, 0.995) << inside << " of " << tested;
}

/// RMS azimuth and inclination error (deg) and 2σ coverage per station temperature.
struct AngleErrors {
  std::map<double, std::array<double, 5>> by_temperature;  // Σ daz², Σ dinc², n, az inside, inc inside
};
void add_errors(const ThermalCase& c, const Calibration& cal, AngleErrors& out) {
  const SensorLog log = parse_sensor_log(c.sim.stations_csv, "stations");
  const SurveyRun run = survey_run(log, &cal, SurveyRunOptions{});
  for (std::size_t i = 0; i < run.stations.size(); ++i) {
    const ThermalStationTruth& t = c.sim.stations[i];
    const SurveyRunStation& s = run.stations[i];
    const double daz = rad2deg(wrap_pi(s.station.orientation.azimuth - deg2rad(t.azimuth_deg)));
    const double dinc = rad2deg(s.station.orientation.pitch) - t.pitch_deg;
    auto& a = out.by_temperature[t.temperature_c];
    a[0] += daz * daz, a[1] += dinc * dinc, a[2] += 1;
    a[3] += std::abs(daz) <= 2 * rad2deg(s.sigma->azimuth);
    a[4] += std::abs(dinc) <= 2 * rad2deg(s.sigma->inclination);
  }
}

// The thermal acceptance test: 20 drifting units (offsets to 3 nT/°C and 0.1 mg/°C, sensitivities to
// 100 ppm/°C, curvature and cubic terms), 25 stations at each of 10, 25, 45 and 75 °C. With the
// compensation each temperature's RMS azimuth and inclination error is ≤ 1.3 × the 25 °C one +
// 0.01° and the 2σ holds 88–99.5 %; without it 75 °C is off by tenths of a degree.
TEST(Thermal, CompensatedStationsAsAccurateAsAtTheReference) {
  AngleErrors with, without;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const ThermalCase c = thermal_case(1.0, seed);
    add_errors(c, c.thermal, with);
    add_errors(c, c.base, without);
  }
  auto rms = [](const std::array<double, 5>& a, int q) { return std::sqrt(a[q] / a[2]); };
  const auto& ref = with.by_temperature.at(25.0);
  for (const auto& [T, a] : with.by_temperature) {
    RecordProperty(fmt::format("T{:g}", T),
                   fmt::format("az {:.4f} inc {:.4f} (uncompensated {:.4f} {:.4f}) cover {:.3f} {:.3f}", rms(a, 0), rms(a, 1),
                               rms(without.by_temperature.at(T), 0), rms(without.by_temperature.at(T), 1), a[3] / a[2],
                               a[4] / a[2]));
    EXPECT_LE(rms(a, 0), 1.3 * rms(ref, 0) + 0.01) << T;
    EXPECT_LE(rms(a, 1), 1.3 * rms(ref, 1) + 0.01) << T;
    for (int q : {3, 4}) {
      EXPECT_GE(a[q] / a[2], 0.88) << T << " " << q;
      EXPECT_LE(a[q] / a[2], 0.995) << T << " " << q;
    }
  }
  EXPECT_GT(rms(without.by_temperature.at(75.0), 0), 0.2);  // the drift is real: tenths of a degree
}

// A tracking recording read at 70 °C by a unit whose drift the calibration knows exactly gives
// the fix the same readings give at T_ref (the compensation inverts the drift: to 1e-6 m), with
// its σ now including the coefficients' covariance (larger than without).
TEST(Thermal, TrackingCompensatesEarthAndCoilReadings) {
  const SimulationSpec unit = simulation_preset(Preset::Paper, 3);
  TrackingSimSpec ts;
  ts.epochs = 5;
  const std::vector<TrackingEpoch> epochs = simulate_tracking(unit, ts);
  const Calibration base = calibrate(simulate_procedure(unit).recording);
  Calibration cal = base;
  cal.thermal = ThermalCalibration{};
  cal.thermal->min_c = -10, cal.thermal->max_c = 80;
  for (auto& t : cal.triads) {
    t.thermal = example_thermal();
    if (t.triad.kind == TriadKind::Accelerometer) t.thermal->offset_coefficients *= 0.01;
    t.thermal->covariance = Eigen::MatrixXd::Identity(t.thermal->parameter_count(), t.thermal->parameter_count()) * 1e-12;
  }
  SensorLog at_ref, at_70;
  for (SensorLog* log : {&at_ref, &at_70}) {
    log->source = "tracking";
    for (const auto& t : unit.triads) log->triads.push_back(Triad{t.name, t.kind});
    log->coils = {"coil1", "coil2"};
  }
  const double dT = 70.0 - cal.thermal->reference_c;
  for (const auto& e : epochs) {
    SensorLog::Row r;
    r.readings = e.earth, r.coil = e.coil, r.coil_moment_N = e.moment_N;
    at_ref.rows.push_back(r);
    for (std::size_t k = 0; k < cal.triads.size(); ++k) {
      const TriadThermal& th = *cal.triads[k].thermal;
      const Eigen::Vector3d o = cal.triads[k].offset;
      r.readings[k] = th.sensitivity_factor(dT).cwiseProduct(e.earth[k] - o) + o + th.offset_drift(dT);
      if (k > 0) r.coil[k - 1] = th.sensitivity_factor(dT).cwiseProduct(e.coil[k - 1]);
    }
    r.temperature_c = 70.0;
    at_70.rows.push_back(r);
  }
  TrackRunOptions o;
  o.acc_sigma_mg = 1.0, o.mag_sigma_nT = 5.0;
  const TrackRun ref = track_recording(at_ref, &base, o), hot = track_recording(at_70, &cal, o);
  for (std::size_t i = 0; i < epochs.size(); ++i) {
    EXPECT_LT((hot.epochs[i].fix.position_N - ref.epochs[i].fix.position_N).norm(), 1e-6) << i;
    EXPECT_EQ(hot.epochs[i].thermal, ThermalStatus::Compensated);
    EXPECT_GT(hot.epochs[i].uncertainty->covariance_N.trace(), ref.epochs[i].uncertainty->covariance_N.trace());
  }
}

// How a row's temperature is used: none → read at T_ref and flagged; beyond the chamber's range
// → flagged; implausible → refused; no thermal terms → untouched.
TEST(Thermal, RowsWithoutOrOutsideTheRangeAreFlagged) {
  Calibration cal;
  cal.triads.resize(1);
  cal.triads[0].triad = Triad{"mag1", TriadKind::Magnetometer};
  cal.triads[0].thermal = example_thermal();
  const std::vector<Triad> triads{cal.triads[0].triad};
  const std::vector<Eigen::Vector3d> m{Eigen::Vector3d(20000, 1000, 44000)};
  EXPECT_EQ(compensate_temperature(&cal, triads, m, 30.0).status, ThermalStatus::None);  // no record: none
  cal.thermal = ThermalCalibration{};
  cal.thermal->min_c = 0, cal.thermal->max_c = 60;
  const CompensatedReadings none = compensate_temperature(&cal, triads, m, std::nullopt);
  EXPECT_EQ(none.status, ThermalStatus::NoTemperature);
  EXPECT_EQ(none.readings[0], m[0]);  // read at T_ref: unchanged
  EXPECT_EQ(compensate_temperature(&cal, triads, m, 45.0).status, ThermalStatus::Compensated);
  EXPECT_EQ(compensate_temperature(&cal, triads, m, 75.0).status, ThermalStatus::OutsideRange);
  EXPECT_THROW(compensate_temperature(&cal, triads, m, 298.15), ArgumentError);
  // A reader refuses a temperature in kelvin with the line and column.
  const std::string csv = "rotation,step,temperature_c,acc_x,acc_y,acc_z,mag1_x,mag1_y,mag1_z\n"
                          "static,0,298.15,0,0,1000,20000,0,44000\n";
  try {
    (void)parse_procedure(csv, "k.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k.csv:2:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("°F or K"), std::string::npos) << e.what();
  }
}

// The calibration JSON keeps every thermal number (17 digits) and the record; a coefficient
// beyond its degree is refused with its key path.
TEST(Thermal, JsonRoundTrip) {
  const ThermalCase c = thermal_case(1.0, 2);
  const Calibration back = calibration_from_json(calibration_to_json(c.thermal), "cal.json");
  ASSERT_TRUE(back.thermal.has_value());
  EXPECT_EQ(back.thermal->reference_c, c.thermal.thermal->reference_c);
  EXPECT_EQ(back.thermal->terms.size(), c.thermal.thermal->terms.size());
  for (std::size_t k = 0; k < back.triads.size(); ++k) {
    ASSERT_EQ(back.triads[k].thermal.has_value(), c.thermal.triads[k].thermal.has_value());
    if (!back.triads[k].thermal) continue;
    EXPECT_EQ(back.triads[k].thermal->offset_coefficients, c.thermal.triads[k].thermal->offset_coefficients);
    EXPECT_EQ(back.triads[k].thermal->sensitivity_coefficients, c.thermal.triads[k].thermal->sensitivity_coefficients);
    EXPECT_EQ(back.triads[k].thermal->covariance, c.thermal.triads[k].thermal->covariance);
  }
  auto j = nlohmann::json::parse(calibration_to_json(c.thermal));
  for (auto& [name, s] : j["sensors"].items())
    if (s.contains("thermal")) {
      s["thermal"]["offset_degree"] = 0;
      try {
        (void)calibration_from_json(j.dump(), "bad.json");
        FAIL() << "no error";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("offset_per_c[0][0]: a coefficient beyond the degree"), std::string::npos)
            << e.what();
      }
      break;
    }
}

}  // namespace
}  // namespace hddcal
