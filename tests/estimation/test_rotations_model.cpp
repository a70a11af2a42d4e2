// The rotations model's analytic Jacobians (estimation/rotations_model.hpp, private) against
// central differences of the sensor model's own functions (core/sensor_model.hpp), over seeded
// random parameters, large misalignments and turntable tilts included.
// (GCC's false -Wmaybe-uninitialized in Ceres' numeric differentiation: tests/CMakeLists.txt.)
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "estimation/rotations_model.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "hddcal/simulation/random.hpp"

namespace hddcal::detail {
namespace {

/// The same residuals written with the sensor model's functions, for numeric differentiation.
struct RollReference {
  Eigen::Vector3d measured;
  double w;
  bool operator()(const double* phi, const double* x, double* r) const {
    const Eigen::Vector3d f_W(x[kTriadField], x[kTriadField + 1], x[kTriadField + 2]);
    const Eigen::Vector3d m = sensor_reading(x + kTriadAngles, x + kTriadOffset, roll_field_H(phi[0], f_W));
    for (int a = 0; a < 3; ++a) r[a] = (measured[a] - m[a]) * w;
    return true;
  }
};
struct AzimuthReference {
  Eigen::Vector3d measured;
  double w;
  bool operator()(const double* psi, const double* x, const double* tau, double* r) const {
    const Eigen::Vector3d f_W(x[kTriadField], x[kTriadField + 1], x[kTriadField + 2]);
    const Eigen::Vector3d m =
        sensor_reading(x + kTriadAngles, x + kTriadOffset, azimuth_field_H(psi[0], tau[0], tau[1], f_W));
    for (int a = 0; a < 3; ++a) r[a] = (measured[a] - m[a]) * w;
    return true;
  }
};

/// Max |analytic − numeric| over residuals and Jacobians, relative to the Jacobian's scale.
double worst_difference(const ceres::CostFunction& analytic, const ceres::CostFunction& numeric,
                        const std::vector<double*>& params) {
  const auto& sizes = analytic.parameter_block_sizes();
  std::vector<std::vector<double>> Ja(sizes.size()), Jn(sizes.size());
  std::vector<double*> pa, pn;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    Ja[i].resize(3 * static_cast<std::size_t>(sizes[i]));
    Jn[i].resize(Ja[i].size());
    pa.push_back(Ja[i].data());
    pn.push_back(Jn[i].data());
  }
  double ra[3], rn[3];
  analytic.Evaluate(params.data(), ra, pa.data());
  numeric.Evaluate(params.data(), rn, pn.data());
  double worst = 0, scale = 0;
  for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(ra[a] - rn[a]));
  for (std::size_t i = 0; i < sizes.size(); ++i)
    for (std::size_t j = 0; j < Ja[i].size(); ++j) {
      worst = std::max(worst, std::abs(Ja[i][j] - Jn[i][j]));
      scale = std::max(scale, std::abs(Jn[i][j]));
    }
  return worst / scale;
}

// Ridders' numeric differentiation reaches ~1e-10 relative on these smooth functions; the
// residual itself must agree to rounding.
TEST(RotationsModel, AnalyticJacobiansMatchNumericDifferentiation) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-0.1, 0.1), turn(-3.1, 3.1), u(-1, 1);
  ceres::NumericDiffOptions ridders;
  ridders.ridders_relative_initial_step_size = 1e-2;
  for (int i = 0; i < 200; ++i) {
    std::array<double, kTriadBlockSize> x{};
    for (int a = 0; a < 3; ++a) {
      x[static_cast<std::size_t>(kTriadAngles + a)] = i % 20 == 0 ? turn(rng) : angle(rng);
      x[static_cast<std::size_t>(kTriadOffset + a)] = 500 * u(rng);
      x[static_cast<std::size_t>(kTriadField + a)] = 40000 * u(rng);
    }
    double phi = turn(rng), psi = turn(rng);
    std::array<double, 2> tau{0.02 * u(rng), 0.02 * u(rng)};
    const Eigen::Vector3d measured = 40000 * draw_vector<3>(u, rng);
    const double w = 1.0 / 8.0;
    const MisalignmentJacobian shared(x.data() + kTriadAngles);
    const AzimuthStepJacobian shared_step(psi, tau.data());
    // Each cost with its shared Jacobians and without (computed in the cost).
    for (const bool use_shared : {true, false}) {
      const RollCost roll(measured, &w, use_shared ? &shared : nullptr);
      const ceres::NumericDiffCostFunction<RollReference, ceres::RIDDERS, 3, 1, kTriadBlockSize> roll_ref(
          new RollReference{measured, w}, ceres::TAKE_OWNERSHIP, 3, ridders);
      EXPECT_LT(worst_difference(roll, roll_ref, {&phi, x.data()}), 1e-9) << "roll sample " << i;
      const AzimuthCost az(measured, &w, use_shared ? &shared : nullptr, use_shared ? &shared_step : nullptr);
      const ceres::NumericDiffCostFunction<AzimuthReference, ceres::RIDDERS, 3, 1, kTriadBlockSize, 2> az_ref(
          new AzimuthReference{measured, w}, ceres::TAKE_OWNERSHIP, 3, ridders);
      EXPECT_LT(worst_difference(az, az_ref, {&psi, x.data(), tau.data()}), 1e-9) << "azimuth sample " << i;
    }
  }
}

// A shared Jacobian computed at other parameters is not used: the cost computes its own.
TEST(RotationsModel, StaleSharedJacobiansAreIgnored) {
  std::array<double, kTriadBlockSize> x{0.01, -0.02, 0.03, 10, 20, 30, 20000, 0, 44000};
  const std::array<double, kTriadBlockSize> other{0.5, 0.4, 0.3, 10, 20, 30, 20000, 0, 44000};
  const MisalignmentJacobian stale(other.data() + kTriadAngles);
  const double w = 1.0;
  double phi = 0.7;
  const Eigen::Vector3d measured(1, 2, 3);
  const RollCost with_stale(measured, &w, &stale), without(measured, &w, nullptr);
  const double* params[] = {&phi, x.data()};
  double r1[3], r2[3];
  with_stale.Evaluate(params, r1, nullptr);
  without.Evaluate(params, r2, nullptr);
  for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(r1[a], r2[a]);
}

}  // namespace
}  // namespace hddcal::detail
