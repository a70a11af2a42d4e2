// Conventions of rotation.hpp against conventions.md, and invariants over seeded samples.
#include "hddcal/core/rotation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

using namespace hddcal;

// conventions.md, "Elementary rotations": passive, Tz(a) = [c s 0; -s c 0; 0 0 1].
TEST(Rotation, PassiveSignsAsInConventions) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  // A frame turned by 90° about z: its x axis is the old y, so the old x reads −y.
  EXPECT_NEAR((Tz(deg2rad(90.0)) * x - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-15);
  // Roll by +90° (right side down): gravity [0,0,g] appears on +y (the right side is now down).
  EXPECT_NEAR((Tx(deg2rad(90.0)) * Eigen::Vector3d(0, 0, 1000) - Eigen::Vector3d(0, 1000, 0)).norm(), 0.0, 1e-12);
  // Pitch nose up by +90°: gravity appears on −x (the nose points away from down).
  EXPECT_NEAR((Ty(deg2rad(90.0)) * Eigen::Vector3d(0, 0, 1000) - Eigen::Vector3d(-1000, 0, 0)).norm(), 0.0, 1e-12);
}

// conventions.md: W is N turned by an azimuth of 270°; in W, x = West, y = North, z = Down.
TEST(Rotation, SiteFrameIsNavTurnedTo270) {
  const Eigen::Matrix3d W_N = Tz(deg2rad(270.0));
  EXPECT_NEAR((W_N * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(0, 1, 0)).norm(), 0.0, 1e-15);   // North = +y
  EXPECT_NEAR((W_N * Eigen::Vector3d(0, -1, 0) - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-15);  // West = +x
  // The paper's field h = [0, 20, 44] µT in W is [20, 0, 44] µT in N.
  EXPECT_NEAR((W_N * Eigen::Vector3d(20000, 0, 44000) - Eigen::Vector3d(0, 20000, 44000)).norm(), 0.0, 1e-9);
}

// Invariants over seeded random angles, including near ±90° pitch (gimbal lock of 3-2-1).
TEST(Rotation, MisalignmentMatrixIsARotationMatchingAngleAxis) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-kPi, kPi), p(-kPi / 2, kPi / 2);
  for (int i = 0; i < 2000; ++i) {
    const double a = u(rng), b = i % 10 == 0 ? kPi / 2 - 1e-9 * i : p(rng), c = u(rng);
    const Eigen::Matrix3d C = misalignment_matrix(a, b, c);
    EXPECT_NEAR((C * C.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
    EXPECT_NEAR(C.determinant(), 1.0, 1e-14);
    // Passive z-y-x equals the transpose of the active x-y-z product.
    const Eigen::Matrix3d active = (Eigen::AngleAxisd(c, Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
    EXPECT_NEAR((C - active.transpose()).norm(), 0.0, 1e-14);
  }
}

TEST(Rotation, WrapPi) {
  EXPECT_DOUBLE_EQ(wrap_pi(3 * kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_pi(-kPi), kPi);
  EXPECT_NEAR(wrap_pi(deg2rad(350.0)), deg2rad(-10.0), 1e-15);
}

// dT/da of each elementary rotation against a central difference (truncation error ~h²/6 of
// the third derivative, ≤ 1e-10 with h = 1e-5 rad) and against the identity dT_i/da = −[e_i]× T_i
// that the analytic Jacobians of the rotations model rely on, over seeded random angles.
TEST(Rotation, ElementaryDerivativesMatchCentralDifferencesAndTheCrossProductForm) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  const double h = 1e-5;
  auto hat = [](const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
  };
  for (int i = 0; i < 500; ++i) {
    const double a = i == 0 ? 0.0 : i == 1 ? kPi / 2 : u(rng);
    EXPECT_NEAR((dTx(a) - (Tx(a + h) - Tx(a - h)) / (2 * h)).norm(), 0.0, 1e-10);
    EXPECT_NEAR((dTy(a) - (Ty(a + h) - Ty(a - h)) / (2 * h)).norm(), 0.0, 1e-10);
    EXPECT_NEAR((dTz(a) - (Tz(a + h) - Tz(a - h)) / (2 * h)).norm(), 0.0, 1e-10);
    EXPECT_NEAR((dTx(a) + hat(Eigen::Vector3d::UnitX()) * Tx(a)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((dTy(a) + hat(Eigen::Vector3d::UnitY()) * Ty(a)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((dTz(a) + hat(Eigen::Vector3d::UnitZ()) * Tz(a)).norm(), 0.0, 1e-15);
  }
}
