// The dipole model and the tracker against the shared tracking example (independent simulator).
#include "hddcal/navigation/tracking/tracking.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "hddcal/io/io.hpp"
#include "hddcal/navigation/tracking/tracking_pipeline.hpp"
#include "hddcal/core/errors.hpp"
#include "estimation/estimators.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "hddcal/simulation/random.hpp"
#include "../../test_helpers.hpp"

using namespace hddcal;

// B = 100 (3 (m·r̂) r̂ − m) / r³ nT: on the axis 2·100·m/r³, on the equator −100·m/r³.
TEST(Dipole, AxisEquatorAndFallOff) {
  const Eigen::Vector3d m(0, 0, 2000);
  for (double r : {1.0, 5.0, 30.0}) {
    EXPECT_NEAR((dipole_field(m, {0, 0, r}) - Eigen::Vector3d(0, 0, 2 * 100 * 2000 / (r * r * r))).norm(), 0.0, 1e-9);
    EXPECT_NEAR((dipole_field(m, {r, 0, 0}) - Eigen::Vector3d(0, 0, -100 * 2000 / (r * r * r))).norm(), 0.0, 1e-9);
    EXPECT_NEAR(dipole_field(m, {0, 0, 2 * r}).norm() * 8.0, dipole_field(m, {0, 0, r}).norm(), 1e-9);
  }
  // Symmetric in r ↔ −r.
  EXPECT_NEAR((dipole_field(m, {3, -4, 5}) - dipole_field(m, {-3, 4, -5})).norm(), 0.0, 1e-12);
}

namespace {
struct Errors {
  std::vector<double> far, all_rel;  // errors at 25–40 m (m); error/range everywhere
};
Errors track_example(const Calibration* cal) {
  const SensorLog log = read_sensor_log(test::data("paper-unit.tracking.csv"));
  const auto truth = test::read_json("paper-unit.tracking.truth.json");
  Errors e;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const auto& row = log.rows[i];
    const CoilFix f = locate_coil(log.triads, row.readings, row.coil, *row.coil_moment_N, cal);
    const auto& t = truth.at(i);
    const Eigen::Vector3d r(t.at("north_m").get<double>(), t.at("east_m").get<double>(), t.at("down_m").get<double>());
    const double err = (f.position_N - r).norm(), range = t.at("distance_m").get<double>();
    if (range >= 25 && range <= 40) e.far.push_back(err);
    e.all_rel.push_back(err / range);
  }
  return e;
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}
}  // namespace

// The paper's tracking check: calibrate the shared procedure, track its 20 epochs: ≤ 0.1 m median and ≤ 0.25 m
// max at 25–40 m, ≤ 1 % of the range everywhere; without correction ≥ 0.5 m median far out.
TEST(Tracker, SharedExampleWithAndWithoutCalibration) {
  const Calibration cal = calibrate_ml(read_procedure(test::data("paper-unit.procedure.csv")));
  const Errors c = track_example(&cal);
  ASSERT_GE(c.far.size(), 4u);
  EXPECT_LE(median(c.far), 0.1);
  EXPECT_LE(*std::max_element(c.far.begin(), c.far.end()), 0.25);
  EXPECT_LE(*std::max_element(c.all_rel.begin(), c.all_rel.end()), 0.01);
  const Errors raw = track_example(nullptr);
  EXPECT_GE(median(raw.far), 0.5);
}

// Any number of magnetometers: an aligned unit (no misalignment, no offset) with a third
// magnetometer off the axis, located without calibration from noise of 0.02 nT: every fix
// within 0.5 % of its range at 5–40 m (the dipole field at 40 m is ~3 nT); the counts of coil
// readings and positions must match the magnetometers.
TEST(Tracker, ThreeMagnetometers) {
  SimulationSpec unit = simulation_preset(Preset::Aligned, 1);
  SimTriad mag3 = unit.triads.back();
  mag3.name = "mag3";
  unit.triads.push_back(mag3);
  TrackingSimSpec spec;
  spec.epochs = 100;
  spec.mag_positions_H = {{0.5, 0.0, 0.0}, {-0.5, 0.0, 0.0}, {0.0, 0.3, 0.0}};
  const auto epochs = simulate_tracking(unit, spec);
  std::vector<Triad> triads;
  for (const auto& t : unit.triads) triads.push_back(Triad{t.name, t.kind});
  TrackingOptions options;
  options.mag_positions_H = spec.mag_positions_H;
  for (const auto& e : epochs) {
    const CoilFix f = locate_coil(triads, e.earth, e.coil, e.moment_N, nullptr, options);
    EXPECT_LE((f.position_N - e.position_N).norm(), 0.005 * e.position_N.norm());
  }
  const auto& e = epochs.front();
  const std::vector<Eigen::Vector3d> two_coils(e.coil.begin(), e.coil.begin() + 2);
  EXPECT_THROW(locate_coil(triads, e.earth, two_coils, e.moment_N, nullptr, options), ArgumentError);
}

// The dipole fit weighted by the coil fields' full covariance. Interference common to
// both magnetometers (σ 0.5 nT per component, the same at both) over independent noise
// (0.02 nT): the weighted fit knows that the difference of the two readings, which carries the
// range, is clean, and so locates the coil better than the fit that takes the noise as
// independent. 300 seeded fixes at 20–30 m, a level unit heading north, no calibration.
TEST(Tracker, FullCovarianceWeightingBeatsIndependentNoise) {
  std::mt19937 rng(20261214);
  std::normal_distribution<double> n01;
  const std::vector<Triad> triads{{"acc", TriadKind::Accelerometer}, {"mag1", TriadKind::Magnetometer}, {"mag2", TriadKind::Magnetometer}};
  // Level, heading north: H = N, gravity [0,0,1000] mg, the field [20000, 0, 44000] nT.
  const std::vector<Eigen::Vector3d> earth{{0, 0, 1000}, {20000, 0, 44000}, {20000, 0, 44000}};
  const double common = 0.5, own = 0.02;
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(6, 6) * own * own;
  for (int a = 0; a < 3; ++a) S(a, a + 3) = S(a + 3, a) = common * common, S(a, a) += common * common, S(a + 3, a + 3) += common * common;
  double sum_w = 0, sum_i = 0;
  const int trials = 300;
  for (int t = 0; t < trials; ++t) {
    const double range = 20 + 10 * (t % 11) / 10.0, az = 0.3 * n01(rng);
    const Eigen::Vector3d r(range * std::cos(az), range * std::sin(az), 2.0 * n01(rng));
    const Eigen::Vector3d m = -1000.0 * r.normalized();
    const Eigen::Vector3d c = common * draw_vector<3>(n01, rng);
    std::vector<Eigen::Vector3d> coil;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d(-0.5, 0, 0)})
      coil.push_back(dipole_field(m, p - r) + c + own * draw_vector<3>(n01, rng));
    TrackingOptions independent;
    independent.coil_noise_nT = std::sqrt(common * common + own * own);
    independent.initial_N = r;
    TrackingOptions weighted = independent;
    weighted.coil_covariance = S;
    sum_i += (locate_coil(triads, earth, coil, m, nullptr, independent).position_N - r).squaredNorm();
    sum_w += (locate_coil(triads, earth, coil, m, nullptr, weighted).position_N - r).squaredNorm();
  }
  const double rms_w = std::sqrt(sum_w / trials), rms_i = std::sqrt(sum_i / trials);
  std::printf("RMS error: weighted %.3f m, independent %.3f m\n", rms_w, rms_i);
  EXPECT_LT(rms_w, 0.5 * rms_i);
  // A covariance that is not positive definite is refused.
  TrackingOptions bad;
  bad.coil_covariance = Eigen::MatrixXd::Zero(6, 6);
  EXPECT_THROW(locate_coil(triads, earth, {{1, 0, 0}, {1, 0, 0}}, {0, 0, 1000}, nullptr, bad), ArgumentError);
}

// A tracking log with an md_m column: one fix per station (md), each the mean of its ok epochs,
// turned to true north; against the truth of those epochs within 4σ of the fix's own
// covariance (which is the epochs' mean covariance: no narrower than one epoch's). The md of
// the options and the log's must agree; an md that changes within an epoch is refused at its
// cell.
TEST(StationFixes, OneFixPerMdOfTheLog) {
  const test::CalibratedUnit unit = test::calibrated_random_unit(11);
  TrackingLogSpec ls;
  ls.placement.epochs = 12;
  ls.placement.moment_Am2 = 2000.0;
  ls.placement.seed = 5;
  const SimulatedTrackingLog sl = simulate_tracking_log(unit.spec, ls);
  // the md of each epoch: 0–5 at 100 m, 6–11 at 130.5 m (the epoch is the second column)
  const auto md_of = [](int epoch) { return epoch < 6 ? "100" : "130.5"; };
  std::string csv;
  std::istringstream in(sl.csv);
  std::string line;
  std::getline(in, line);
  csv += line + ",md_m\n";
  while (std::getline(in, line)) {
    const std::size_t a = line.find(','), b = line.find(',', a + 1);
    csv += line + "," + md_of(std::stoi(line.substr(a + 1, b - a - 1))) + "\n";
  }
  const auto path = std::filesystem::temp_directory_path() / "hddcal_test_station_fixes.csv";
  std::ofstream(path, std::ios::binary) << csv;
  const TrackRun run = track_log(path, &unit.calibration, TrackRunOptions{});
  ASSERT_EQ(run.epochs.size(), 12u);
  EXPECT_EQ(*run.epochs[5].md_m, 100.0);
  EXPECT_EQ(*run.epochs[6].md_m, 130.5);
  StationFixOptions o;
  o.coil_N = Eigen::Vector3d(10, 150, 2);
  o.coil_sigma_m = 0.02;
  o.declination_rad = deg2rad(7.5);
  const StationFixes f = station_fixes(run, o);
  ASSERT_EQ(f.fixes.size() + f.left_out.size(), 2u);
  const Eigen::Matrix3d T = Eigen::AngleAxisd(o.declination_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const PathFix& fix : f.fixes) {
    Eigen::Vector3d truth = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t e = 0; e < run.epochs.size(); ++e)
      if (*run.epochs[e].md_m == fix.md_m && run.epochs[e].quality.ok()) truth += sl.epochs[e].position_N, ++n;
    ASSERT_GT(n, 0);
    const Eigen::Vector3d err = fix.rel_N - T * (truth / n);
    EXPECT_LT(err.norm(), 4.0 * std::sqrt(fix.rel_covariance_N.trace())) << "md " << fix.md_m;
    EXPECT_EQ(fix.coil_N, o.coil_N);
  }
  o.md_m = 100.0;  // the log says 130.5 for half of its epochs
  EXPECT_THROW(station_fixes(run, o), InconsistentError);
  // md_m changing within epoch 3
  std::string bad = csv;
  const std::size_t at = bad.find(",3,");
  const std::size_t end = bad.find('\n', at);
  const std::size_t comma = bad.rfind(',', end);
  bad.replace(comma + 1, end - comma - 1, "101");
  std::ofstream(path, std::ios::binary) << bad;
  try {
    track_log(path, &unit.calibration, TrackRunOptions{});
    ADD_FAILURE() << "an md that changes within an epoch was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("within epoch '3'"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}
