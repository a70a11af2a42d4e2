// Demodulation of tracking-log epochs against synthetic epochs with known coil fields: white
// noise 1 nT, mains 3 nT common to the magnetometers, an Earth-field drift, a current that
// settles with a 5 ms time constant after each switch (the shared logs' conditions).
#include "hddcal/navigation/tracking/demodulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/random.hpp"
#include "../../test_helpers.hpp"

using namespace hddcal;

namespace {

struct Synthetic {
  EpochSamples samples;
  std::vector<Eigen::Vector3d> coil;  // true coil field at positive current, per magnetometer
};

/// 5 s at 200 Hz, a 2 Hz square wave (frequency × (1 + f_err), switch-on at t0), two
/// magnetometers; with `sync` the coil_state column.
Synthetic synthetic(std::mt19937_64& rng, bool sync, double f_err, double t0) {
  std::normal_distribution<double> N(0.0, 1.0);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Synthetic s;
  const Eigen::Vector3d earth[2] = {{20000, 1000, 44000}, {20300, 900, 43800}};
  for (int m = 0; m < 2; ++m) s.coil.push_back(5 * draw_vector<3>(U, rng));
  const Eigen::Vector3d mains_dir = draw_vector<3>(U, rng).normalized();
  const double f = 2.0 * (1.0 + f_err), mains_phase = 3 * U(rng);
  for (int i = 0; i < 1000; ++i) {
    const double t = i / 200.0;
    const double u = (t - t0) * f - std::floor((t - t0) * f);
    const int state = u < 0.5 ? 1 : -1;
    const double since = std::fmod(u, 0.5) / f;  // time since the last switch
    const double current = state * (1.0 - 2.0 * std::exp(-since / 0.005));  // settling from −state
    std::vector<Eigen::Vector3d> r{Eigen::Vector3d(0, 0, 1000) + 2.0 * draw_vector<3>(N, rng)};
    for (int m = 0; m < 2; ++m)
      r.push_back(earth[m] + Eigen::Vector3d::Constant(2.0 / 60.0 * t) + current * s.coil[m] +
                  3.0 * std::sin(2 * kPi * 50.0 * t + mains_phase) * mains_dir +
                  draw_vector<3>(N, rng));
    s.samples.time_s.push_back(t);
    s.samples.readings.push_back(r);
    if (sync) s.samples.coil_state.push_back(state);
  }
  s.samples.epoch = std::string(1, '0');  // not = "0": GCC 12 warns falsely there (bug 105329)
  return s;
}

const std::vector<Triad> kTriads{{"acc", TriadKind::Accelerometer}, {"mag1", TriadKind::Magnetometer},
                                 {"mag2", TriadKind::Magnetometer}};

}  // namespace

// Synchronous detection, 200 epochs: every coil component's error over its stated σ has RMS
// 0.85–1.15 (the stated covariance is the truth's, the mains common to both magnetometers).
TEST(Demodulation, SynchronousAmplitudesAndTheirCovariance) {
  std::mt19937_64 rng(7);
  std::vector<double> z;
  for (int k = 0; k < 200; ++k) {
    const Synthetic s = synthetic(rng, true, 0.0, 0.0);
    const DemodulatedEpoch d = demodulate_epoch(kTriads, s.samples, {}, "synthetic");
    for (int m = 0; m < 2; ++m)
      for (int a = 0; a < 3; ++a)
        z.push_back((d.coil[static_cast<std::size_t>(m)][a] - s.coil[static_cast<std::size_t>(m)][a]) /
                    std::sqrt(d.coil_covariance(3 * m + a, 3 * m + a)));
  }
  EXPECT_GE(test::rms(z), 0.85);
  EXPECT_LE(test::rms(z), 1.15);
  EXPECT_GE(test::fraction_within(z, 2.0), 0.93);
}

// Asynchronous: the frequency off by 0.3 % and an unknown phase. In 50 epochs the coil field is
// recovered up to its sign within 5σ, the frequency within 0.05 %, and every switch of the
// epoch to within a quarter of a sample ("well under a sample"; measured 0.70 ms
// of the 5 ms sample, ±0.03 % in frequency): the search models the current's settling, so its
// residual is continuous in the switch times.
TEST(Demodulation, AsynchronousFrequencyPhaseAndPolarity) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> phase(0.0, 0.5);
  DemodulationOptions o;
  o.coil_frequency_hz = 2.0;
  double worst_switch_s = 0;
  for (int k = 0; k < 50; ++k) {
    const double t0 = phase(rng);
    const Synthetic s = synthetic(rng, false, 0.003, t0);
    const DemodulatedEpoch d = demodulate_epoch(kTriads, s.samples, o, "synthetic");
    EXPECT_NEAR(d.frequency_hz, 2.006, 0.0005 * 2.006);  // measured within ±0.03 %
    // Every switch of the epoch placed to well under a sample (5 ms): within a quarter of one,
    // at the middle and at both ends (where a frequency error moves them most). The polarity
    // is the fit's, so switches are compared modulo half a period.
    const double half_true = 0.5 / 2.006, half_est = 0.5 / d.frequency_hz;
    const double t0_est = s.samples.time_s.front() + d.phase_s;
    for (double t : {0.0, 2.5, 5.0}) {
      const double k_true = std::round((t - t0) / half_true), k_est = std::round((t - t0_est) / half_est);
      double diff = (t0_est + k_est * half_est) - (t0 + k_true * half_true);
      diff -= half_true * std::round(diff / half_true);
      worst_switch_s = std::max(worst_switch_s, std::abs(diff));
    }
    const double sign = d.coil[0].dot(s.coil[0]) >= 0 ? 1.0 : -1.0;
    for (int m = 0; m < 2; ++m)
      for (int a = 0; a < 3; ++a)
        EXPECT_LE(std::abs(sign * d.coil[static_cast<std::size_t>(m)][a] - s.coil[static_cast<std::size_t>(m)][a]),
                  5 * std::sqrt(d.coil_covariance(3 * m + a, 3 * m + a)));
  }
  std::printf("worst switch time error %.3f ms (a sample is 5 ms)\n", 1e3 * worst_switch_s);
  EXPECT_LE(worst_switch_s, 0.25 / 200.0);
}

// A synchronous log reports the frequency its coil_state column shows, not the option's nominal
// one: a 3 Hz coil read with the default 2 Hz within 0.5 % (switch times quantised to the 5 ms
// sample over a 5 s epoch: ±0.1 %).
TEST(Demodulation, SynchronousFrequencyIsTheColumns) {
  std::mt19937_64 rng(11);
  const Synthetic s = synthetic(rng, true, 0.5, 0.0);  // 2 Hz × 1.5
  DemodulationOptions o;
  ASSERT_EQ(o.coil_frequency_hz, 2.0);
  const DemodulatedEpoch d = demodulate_epoch(kTriads, s.samples, o, "synthetic");
  EXPECT_NEAR(d.frequency_hz, 3.0, 0.005 * 3.0);
}
