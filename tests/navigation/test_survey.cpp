// Orientation from gravity and field: round trips over every quadrant and the seams.
#include "hddcal/navigation/survey.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "hddcal/core/rotation.hpp"

using namespace hddcal;

namespace {
// f_H = Tx(R) Ty(P) Tz(A) f_N built independently from active AngleAxis rotations.
Eigen::Matrix3d housing_from_nav_reference(double A, double P, double R) {
  return (Eigen::AngleAxisd(A, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(P, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(R, Eigen::Vector3d::UnitX()))
      .toRotationMatrix()
      .transpose();
}
double angle_diff(double a, double b) { return std::abs(wrap_pi(a - b)); }
}  // namespace

TEST(Survey, OrientationRoundTripAllQuadrantsAndSeams) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> az(0, 2 * kPi), pitch(deg2rad(-89), deg2rad(89)), roll(-kPi, kPi);
  const Eigen::Vector3d g_N(0, 0, 1000), b_N(20000, 0, 44000);  // mg; nT in N (conventions.md)
  const double seams[] = {0.0, 1e-7, 2 * kPi - 1e-7, kPi / 2, kPi, 3 * kPi / 2};
  for (int i = 0; i < 5000; ++i) {
    double A = az(rng), P = pitch(rng), R = roll(rng);
    if (i < 36) A = seams[i % 6], R = (i / 6) % 2 ? kPi - 1e-7 : -kPi + 1e-7;  // ±180° roll seam
    if (i >= 36 && i < 48) P = (i % 2 ? 1 : -1) * deg2rad(89.0);
    const Eigen::Matrix3d C = housing_from_nav_reference(A, P, R);
    const Orientation o = orientation_from(C * g_N, C * b_N);
    ASSERT_LT(angle_diff(o.azimuth, A), 1e-9) << i;
    ASSERT_LT(angle_diff(o.pitch, P), 1e-9) << i;
    ASSERT_LT(angle_diff(o.roll, R), 1e-9) << i;
    EXPECT_GE(o.azimuth, 0.0);
    EXPECT_LT(o.azimuth, 2 * kPi);
  }
}

TEST(Survey, LevelUnitPointingWestReadsAzimuth270) {
  // conventions.md: in W (axis West, level, mark up) the field reads [0, 20000, 44000] nT.
  const Orientation o = orientation_from({0, 0, 1000}, {0, 20000, 44000});
  EXPECT_NEAR(rad2deg(o.azimuth), 270.0, 1e-12);
  EXPECT_NEAR(o.pitch, 0.0, 1e-15);
  EXPECT_NEAR(o.roll, 0.0, 1e-15);
  // dip = atan(44000 / 20000) = 65.56°.
  EXPECT_NEAR(rad2deg(dip_angle({0, 0, 1000}, {0, 20000, 44000})), rad2deg(std::atan2(44000.0, 20000.0)), 1e-12);
}

TEST(Survey, QualityChecksAgainstReference) {
  const std::vector<Triad> triads{{"acc", TriadKind::Accelerometer}, {"mag1", TriadKind::Magnetometer}};
  SurveyOptions o;
  o.reference_field_nT = std::hypot(20000.0, 44000.0);
  o.reference_dip_deg = rad2deg(std::atan2(44000.0, 20000.0));
  o.reference_gravity_mg = 1000.0;
  const auto good = survey_station(triads, {{0, 0, 1000}, {0, 20000, 44000}}, nullptr, o);
  EXPECT_TRUE(good.pass);
  EXPECT_NEAR(*good.field_error_nT, 0.0, 1e-9);
  // 400 nT too much field: |ΔB| > 300 nT fails.
  const double s = 1.0 + 400.0 / *o.reference_field_nT;
  const auto bad = survey_station(triads, {{0, 0, 1000}, {0, 20000 * s, 44000 * s}}, nullptr, o);
  EXPECT_FALSE(bad.pass);
  EXPECT_NEAR(*bad.field_error_nT, 400.0, 1e-6);
}
