// The covariance of fixes from raw tracking logs, by Monte Carlo over logs from
// hddcal's own log simulator (simulate_tracking_log: the shared logs' conditions — white
// noise 2 mg and 1 nT per sample, 3 nT mains common to the magnetometers, an Earth-field drift
// of 2 nT/min, a current settling with 5 ms): 25 units at random misalignments, each
// calibrated by ml from its own simulated procedure, 20 epochs each at 5–40 m, written as a
// log, read back, demodulated and located. For an honest covariance, per component the RMS
// of error/σ lies in 0.9–1.1 and 93–97 % of the errors lie within 2σ (Gaussian 95.4 %; the
// binomial 1σ of 500 draws is 0.9 %).
#include "hddcal/navigation/tracking/epoch_fix.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "../../test_helpers.hpp"

using namespace hddcal;

namespace {

struct Coverage {
  std::vector<double> z[3];
  std::vector<double> error_m, range_m, sigma_m;
};

/// The fixes of `units` simulated units' logs (sync or not), their z-scores.
Coverage log_coverage(int units, bool synchronous, std::uint64_t seed0) {
  Coverage c;
  const auto path = std::filesystem::temp_directory_path() /
                    ("hddcal_test_epoch_fix_" + std::to_string(seed0) + (synchronous ? "_sync" : "_async") + ".csv");
  for (int u = 0; u < units; ++u) {
    const test::CalibratedUnit unit = test::calibrated_random_unit(seed0 + u);
    const SimulationSpec& spec = unit.spec;
    const Calibration& cal = unit.calibration;  // a reference, not a binding: the lambda below takes it
    TrackingLogSpec ls;
    ls.placement.epochs = 20;
    ls.placement.moment_Am2 = 1000.0;
    ls.placement.seed = 10 * (seed0 + u) + 1;
    ls.synchronous = synchronous;
    const SimulatedTrackingLog sl = simulate_tracking_log(spec, ls);
    std::ofstream(path, std::ios::binary) << sl.csv;
    std::vector<Triad> triads;
    bool has_state = false;
    std::size_t e = 0;
    read_tracking_log(path, 0.0, [&](const std::vector<Triad>& t, bool s) { triads = t, has_state = s; },
                      [&](const EpochSamples& samples) {
                        const DemodulatedEpoch d = demodulate_epoch(triads, samples, {}, path.string());
                        const EpochFix f = locate_epoch(triads, d, *samples.moment_N, &cal, {}, has_state);
                        const Eigen::Vector3d err = f.fix.position_N - sl.epochs.at(e).position_N;
                        for (int a = 0; a < 3; ++a) c.z[a].push_back(err[a] / f.uncertainty.sigma_N[a]);
                        c.error_m.push_back(err.norm());
                        c.range_m.push_back(sl.epochs.at(e).position_N.norm());
                        c.sigma_m.push_back(std::sqrt(f.uncertainty.covariance_N.trace()));
                        ++e;
                      });
    EXPECT_EQ(e, 20u);
  }
  std::filesystem::remove(path);
  return c;
}

/// The accuracy against range (the note's table): per bin the median and 95th percentile of
/// the error and the mean σ (√trace), printed.
void print_accuracy(const Coverage& c, const char* what) {
  for (const auto& [lo, hi] : {std::pair{5.0, 10.0}, {10.0, 20.0}, {20.0, 30.0}, {30.0, 40.0}}) {
    std::vector<double> e, s;
    for (std::size_t i = 0; i < c.range_m.size(); ++i)
      if (c.range_m[i] >= lo && c.range_m[i] < hi) e.push_back(c.error_m[i]), s.push_back(c.sigma_m[i]);
    if (e.empty()) continue;
    std::sort(e.begin(), e.end());
    double mean = 0;
    for (double x : s) mean += x / static_cast<double>(s.size());
    std::printf("%s %2.0f–%2.0f m: %3zu fixes, median %.3f m, 95th percentile %.3f m, mean σ %.3f m\n", what, lo, hi,
                e.size(), e[e.size() / 2], e[std::min(e.size() - 1, static_cast<std::size_t>(0.95 * e.size()))], mean);
  }
}

void expect_coverage(const Coverage& c, double rms_lo, double rms_hi, double in_lo, double in_hi, const char* what) {
  print_accuracy(c, what);
  for (int a = 0; a < 3; ++a) {
    std::printf("%s %s: RMS of error/σ %.3f, within 2σ %.1f %% (%zu fixes)\n", what,
                a == 0 ? "north" : a == 1 ? "east" : "down", test::rms(c.z[a]), 100 * test::fraction_within(c.z[a], 2.0),
                c.z[a].size());
    EXPECT_GE(test::rms(c.z[a]), rms_lo);
    EXPECT_LE(test::rms(c.z[a]), rms_hi);
    EXPECT_GE(test::fraction_within(c.z[a], 2.0), in_lo);
    EXPECT_LE(test::fraction_within(c.z[a], 2.0), in_hi);
  }
}

}  // namespace

TEST(EpochFix, MonteCarloCoverageOfSynchronousLogs) {
  const Coverage c = log_coverage(25, true, 500);
  ASSERT_EQ(c.z[0].size(), 500u);
  expect_coverage(c, 0.9, 1.1, 0.93, 0.97, "sync");
}

// Asynchronous logs (no coil_state; the coil 0.1 % off 2 Hz at a random phase and polarity):
// 5 units × 20 epochs, the frequency, phase and polarity found by the fit. With 100 fixes the
// binomial 1σ of the 2σ coverage is 2.1 %: RMS of error/σ within 0.85–1.15, 90–99 % within 2σ.
TEST(EpochFix, MonteCarloCoverageOfAsynchronousLogs) {
  const Coverage c = log_coverage(5, false, 700);
  ASSERT_EQ(c.z[0].size(), 100u);
  expect_coverage(c, 0.85, 1.15, 0.90, 0.99, "async");
}
