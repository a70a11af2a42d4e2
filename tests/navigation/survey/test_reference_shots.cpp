// Reference shots (navigation/survey/reference_shots.hpp): a random unit, calibrated from its own
// simulated procedure, laid on a line of true azimuth 63.2° at 5 spots, 2 shots forward and 2
// back at each (rolls 0/90° and 180/270°), the housing laid on the line by eye at each shot
// (0.1° 1σ, the option's default), the field's own declination 10.3°
// (a crustal anomaly of 0.8° beside the WMM's 9.5°), noise as the procedure's. Measured: the
// site's declination, field and dip within 3σ of the truth in every one of 20 draws; a spot
// over steel (+400 nT, the declination turned 1°) named and left out; one spot alone refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/navigation/survey/reference_shots.hpp"
#include "hddcal/navigation/survey/survey.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace hddcal {
namespace {

constexpr double kLineDeg = 63.2, kDeclinationDeg = 10.3, kDipDeg = 65.4, kFieldNt = 51200.0;

/// The site's field in N (true north, east, down) with the declination turned by `extra_deg`
/// and the total grown by `extra_nT` (steel under a spot).
Eigen::Vector3d field_N(double extra_deg = 0, double extra_nT = 0) {
  const double D = deg2rad(kDeclinationDeg + extra_deg), I = deg2rad(kDipDeg), F = kFieldNt + extra_nT;
  return {F * std::cos(I) * std::cos(D), F * std::cos(I) * std::sin(D), F * std::sin(I)};
}

/// The shots of `spots` spots (spot 2 over steel where `steel`), readings through the unit's
/// true misalignments and offsets with the procedure's noise.
SensorLog shots_of(const SimulationSpec& unit, int spots, bool steel, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N01(0, 1);
  SensorLog log;
  log.source = "shots.csv";
  for (const auto& t : unit.triads) log.triads.push_back(Triad{t.name, t.kind});
  log.id_names = {"station", "direction"};
  for (int p = 0; p < spots; ++p)
    for (const bool forward : {true, false})
      for (const double roll : forward ? std::vector<double>{0, 90} : std::vector<double>{180, 270}) {
        Orientation o;
        o.azimuth = deg2rad(kLineDeg + (forward ? 0.0 : 180.0) + 0.1 * N01(rng));
        o.pitch = deg2rad(0.2 * N01(rng)), o.roll = deg2rad(roll);
        const Eigen::Matrix3d C = C_housing_nav(o);
        const Eigen::Vector3d b = steel && p == 2 ? field_N(1.0, 400.0) : field_N();
        SensorLog::Row row;
        row.ids = {"spot" + std::to_string(p + 1), forward ? "forward" : "back"};
        for (const auto& t : unit.triads) {
          const bool acc = t.kind == TriadKind::Accelerometer;
          const Eigen::Vector3d f_H = C * (acc ? Eigen::Vector3d(0, 0, 1000.0) : b);
          const Eigen::Vector3d angles = t.misalignment_deg * kPi / 180;
          const double sigma = acc ? unit.acc_noise_mg : unit.mag_noise_nT;
          const Eigen::Vector3d noise(sigma * N01(rng), sigma * N01(rng), sigma * N01(rng));
          row.readings.push_back(sensor_reading(angles.data(), t.offset.data(), f_H) + noise);
        }
        log.rows.push_back(row);
      }
  return log;
}

ReferenceShotsOptions on_the_line() {
  ReferenceShotsOptions o;
  o.line_azimuth_deg = kLineDeg;
  return o;
}

TEST(ReferenceShots, TheSitesFieldWithinItsSigma) {
  int inside = 0;
  double worst_z = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const SimulationSpec unit = simulation_preset(Preset::Random, seed);
    const Calibration cal = calibrate(simulate_procedure(unit).recording);
    const ReferenceShots r = reference_from_shots(shots_of(unit, 5, false, seed + 100), cal, on_the_line());
    EXPECT_EQ(r.used, 5) << seed;
    const double zd = std::abs(rad2deg(r.reference.declination_rad) - kDeclinationDeg) / rad2deg(*r.reference.declination_sigma_rad);
    const double zf = std::abs(r.reference.field_nT - kFieldNt) / *r.reference.field_sigma_nT;
    const double zi = std::abs(rad2deg(r.reference.dip_rad) - kDipDeg) / rad2deg(*r.reference.dip_sigma_rad);
    worst_z = std::max({worst_z, zd, zf, zi});
    inside += zd <= 3 && zf <= 3 && zi <= 3;
    // The declination's σ: the line's 0.05° and the calibration's, a few hundredths of a degree.
    EXPECT_GT(rad2deg(*r.reference.declination_sigma_rad), 0.05) << seed;
    EXPECT_LT(rad2deg(*r.reference.declination_sigma_rad), 0.15) << seed;
  }
  std::printf("within 3σ in %d of 20 draws; the largest deviation %.2fσ\n", inside, worst_z);
  EXPECT_GE(inside, 19);
}

TEST(ReferenceShots, ASpotOverSteelIsNamedAndLeftOut) {
  const SimulationSpec unit = simulation_preset(Preset::Random, 4);
  const Calibration cal = calibrate(simulate_procedure(unit).recording);
  const ReferenceShots r = reference_from_shots(shots_of(unit, 5, true, 7), cal, on_the_line());
  EXPECT_EQ(r.used, 4);
  ASSERT_EQ(r.spots.size(), 5u);
  EXPECT_FALSE(r.spots[2].used);
  EXPECT_EQ(r.spots[2].name, "spot3");
  EXPECT_NE(r.spots[2].reason.find("from the other spots"), std::string::npos) << r.spots[2].reason;
  EXPECT_NEAR(rad2deg(r.reference.declination_rad), kDeclinationDeg, 3 * rad2deg(*r.reference.declination_sigma_rad));
  EXPECT_NEAR(r.reference.field_nT, kFieldNt, 3 * *r.reference.field_sigma_nT);
  // One spot alone cannot be checked: refused; a spot without its back shots refused naming it.
  EXPECT_THROW(reference_from_shots(shots_of(unit, 1, false, 8), cal, on_the_line()), InconsistentError);
  SensorLog half = shots_of(unit, 3, false, 9);
  half.rows.erase(half.rows.begin() + 2, half.rows.begin() + 4);  // spot1's back shots
  try {
    reference_from_shots(half, cal, on_the_line());
    ADD_FAILURE() << "a spot without back shots was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("spot 'spot1' has 2 forward and 0 back"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hddcal
