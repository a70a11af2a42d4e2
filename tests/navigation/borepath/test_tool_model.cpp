// The unit's own tool model: its sensor terms are the calibration's σ (by construction of a
// calibration with a known covariance), its other terms the base's; the OWSG table it is
// written as reads back to the same model (round trip) and the same path covariance.
#include "hddcal/navigation/borepath/tool_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"
#include "hddcal/output/export.hpp"

using namespace hddcal;

namespace {

/// A triad calibration with a diagonal covariance of the given σ (angles in rad, offsets in
/// the triad's unit) and, optionally, σ of K's six entries.
TriadCalibration triad(const char* name, TriadKind kind, const Eigen::Vector3d& angle_sigma,
                       const Eigen::Vector3d& offset_sigma, double noise) {
  TriadCalibration t;
  t.triad = Triad{name, kind};
  Eigen::Matrix<double, 6, 1> s;
  s << angle_sigma, offset_sigma;
  t.covariance = Eigen::Matrix<double, 6, 6>(s.cwiseAbs2().asDiagonal());
  t.noise_sigma = noise;
  return t;
}

const ErrorTerm& term(const ErrorModel& m, const std::string& code) {
  for (const auto& t : m.terms)
    if (t.code == code) return t;
  throw std::runtime_error("no term " + code);
}

Calibration unit_calibration() {
  Calibration cal;
  cal.triads.push_back(triad("acc", TriadKind::Accelerometer, {deg2rad(0.01), deg2rad(0.02), deg2rad(0.05)},
                             {0.3, 0.4, 0.0}, 2.0));
  cal.triads.push_back(triad("mag1", TriadKind::Magnetometer, {deg2rad(0.03), deg2rad(0.04), 0.0}, {6.0, 8.0, 0.0}, 40.0));
  cal.triads.push_back(triad("mag2", TriadKind::Magnetometer, {deg2rad(0.03), deg2rad(0.04), 0.0}, {6.0, 0.0, 8.0}, 40.0));
  return cal;
}

}  // namespace

TEST(ToolModel, SensorTermsAreTheCalibrationsSigma) {
  const ErrorModel base = builtin_rev5_model();
  const ToolModel tm = tool_error_model(unit_calibration(), base);
  const double g = 9.80665e-3;  // m/s² per mg
  // Accelerometer: x (the tool's z) 0.3 mg; y, z RMS of 0.4 and 0 = 0.4/√2 mg.
  EXPECT_NEAR(term(tm.model, "ABZ").magnitude, 0.3 * g, 1e-15);
  EXPECT_NEAR(term(tm.model, "ABXY-TI1S").magnitude, 0.4 / std::sqrt(2.0) * g, 1e-15);
  EXPECT_NEAR(term(tm.model, "ABXY-TI1S").magnitude_as_given, 0.4 / std::sqrt(2.0) * g, 1e-15);  // unit m/s2
  // The mean of two magnetometers of 6 nT each along x: 6/√2 nT; across: √(8²/2 + 8²/2)/2 / ... per axis.
  EXPECT_NEAR(term(tm.model, "MBZ").magnitude, std::sqrt(2 * 36.0) / 2, 1e-12);
  EXPECT_NEAR(term(tm.model, "MBXY-TI2S").magnitude, std::sqrt(2 * 32.0) / 2, 1e-12);
  // Axis tilt: RMS over acc (γ 0.01°, δ 0.02°) and the mean magnetometer (0.03°, 0.04°, /√2).
  const double acc_tilt = std::sqrt((0.01 * 0.01 + 0.02 * 0.02) / 2), mag_tilt = std::sqrt((0.03 * 0.03 + 0.04 * 0.04) / 2) / std::sqrt(2.0);
  const double tilt = std::sqrt((acc_tilt * acc_tilt + mag_tilt * mag_tilt) / 2);
  EXPECT_NEAR(term(tm.model, "XYM3E-CAL").magnitude_as_given, tilt, 1e-12);  // deg
  EXPECT_NEAR(term(tm.model, "XYM1-CAL").magnitude, deg2rad(tilt), 1e-15);
  EXPECT_EQ(term(tm.model, "XYM1-CAL").propagation, term(base, "XYM1").propagation);
  EXPECT_EQ(term(tm.model, "XYM3E-CAL").propagation, term(base, "XYM3E").propagation);
  // The tool in the hole stays the base's (0.1°, 0.3°); the calibration's tilt turns the
  // measured attitude, the housing's tilt in the hole does not.
  for (const char* code : {"XYM1", "XYM2", "XYM3E", "XYM4E"}) {
    EXPECT_EQ(term(tm.model, code).magnitude, term(base, code).magnitude) << code;
    EXPECT_FALSE(turns_measured_attitude(term(tm.model, code))) << code;
    EXPECT_TRUE(turns_measured_attitude(term(tm.model, std::string(code) + "-CAL"))) << code;
  }
  // No K estimated: the scale terms and every non-sensor term stay the base's.
  for (const char* code : {"ASZ", "MSXY-TI1S", "DEC-OS", "AMIL", "SAGE", "DSFS", "XCLH"})
    EXPECT_EQ(term(tm.model, code).magnitude, term(base, code).magnitude) << code;
  // Noise twins, random: the accelerometer's 2 mg, the mean magnetometer's 40/√2 nT.
  EXPECT_EQ(term(tm.model, "ABZ-R").propagation, Propagation::Random);
  EXPECT_NEAR(term(tm.model, "ABZ-R").magnitude, 2.0 * g, 1e-15);
  EXPECT_NEAR(term(tm.model, "MBZ-R").magnitude, 40.0 / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(tm.model.terms.size(), base.terms.size() + 6 + 4);  // 6 noise twins, 4 tilt terms
}

TEST(ToolModel, WithoutCovarianceIsRefused) {
  Calibration cal = unit_calibration();
  cal.triads[1].covariance.reset();
  EXPECT_THROW(tool_error_model(cal, builtin_rev5_model()), ArgumentError);
}

TEST(ToolModel, OwsgTableRoundTrip) {
  const ToolModel tm = tool_error_model(unit_calibration(), builtin_rev5_model());
  const ErrorModel back = parse_error_model(error_model_to_csv(tm.model), "unit.model.csv");
  ASSERT_EQ(back.terms.size(), tm.model.terms.size());
  for (std::size_t i = 0; i < back.terms.size(); ++i) {
    const auto &a = tm.model.terms[i], &b = back.terms[i];
    EXPECT_EQ(a.code, b.code);
    EXPECT_NEAR(b.magnitude, a.magnitude, 1e-8 * std::abs(a.magnitude));
    EXPECT_EQ(a.propagation, b.propagation) << a.code;  // errata written corrected: none applied again
    EXPECT_TRUE(b.erratum.empty()) << a.code;
    EXPECT_EQ(a.azimuth, b.azimuth);
    EXPECT_EQ(a.singular_east, b.singular_east);
    EXPECT_EQ(a.comment, b.comment);  // the XCL comment holds a comma: quoted and back
  }
  // The same covariance along a path from the model and from its table.
  SiteReference ref;
  ref.dip_rad = deg2rad(65.6);
  std::vector<BoreStation> s;
  for (int k = 0; k <= 50; ++k) s.push_back({9.6 * k, deg2rad(80.0 + 0.2 * k), deg2rad(90.0), ""});
  ErrorModel again = back;
  again.info = tm.model.info;
  const auto u1 = path_uncertainty(s, tm.model, ref, options_for(tm.model));
  const auto u2 = path_uncertainty(s, again, ref, options_for(again));
  EXPECT_LT((u1.covariance_N.back() - u2.covariance_N.back()).norm(), 1e-7 * u1.covariance_N.back().norm());
}
