#include "hddcal/navigation/tracking/demodulation.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <limits>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {
namespace {

/// Phase steps of the asynchronous search per coil period, and golden-section refinements.
constexpr int kPhaseSteps = 16, kFrequencySteps = 7, kRefinements = 25;

/// The square wave's sign at t for frequency f and switch-on time t0: +1 in the first half.
int square(double t, double f, double t0) {
  const double u = (t - t0) * f;
  return u - std::floor(u) < 0.5 ? 1 : -1;
}

/// The current's settling time constant the square wave's search models (s): a current that
/// "settles within about 20 ms" (formats.md) is an exponential of about 5 ms.
constexpr double kSearchTau_s = 0.005;

/// Time since the last switch of the square wave (f, t0) before t.
double since_switch(double t, double f, double t0) {
  const double half = 0.5 / f, u = std::fmod(t - t0, half);
  return u < 0 ? u + half : u;
}

struct Design {
  std::vector<std::size_t> rows;  ///< samples used
  Eigen::MatrixXd X;              ///< n × p: 1, t − t̄, s(t), mains cos/sin
  int coil_column = 2;
};

/// The design of the epoch for the square wave s (per sample; 0 where unknown or settling).
Design design(const EpochSamples& e, const std::vector<double>& s, const std::vector<bool>& keep, double t_mid,
              const DemodulationOptions& o) {
  const double rate = (e.time_s.size() - 1) / (e.time_s.back() - e.time_s.front());
  std::vector<double> mains;
  for (int h = 1; h <= o.mains_harmonics; ++h)
    if (h * o.mains_hz < 0.45 * rate) mains.push_back(h * o.mains_hz);
  Design d;
  for (std::size_t i = 0; i < e.time_s.size(); ++i)
    if (keep[i]) d.rows.push_back(i);
  const auto n = static_cast<Eigen::Index>(d.rows.size());
  d.X.resize(n, 3 + 2 * static_cast<Eigen::Index>(mains.size()));
  for (Eigen::Index r = 0; r < n; ++r) {
    const std::size_t i = d.rows[static_cast<std::size_t>(r)];
    const double t = e.time_s[i];
    d.X(r, 0) = 1.0;
    d.X(r, 1) = t - t_mid;
    d.X(r, 2) = s[i];
    for (std::size_t h = 0; h < mains.size(); ++h) {
      d.X(r, 3 + 2 * static_cast<Eigen::Index>(h)) = std::cos(2 * kPi * mains[h] * t);
      d.X(r, 4 + 2 * static_cast<Eigen::Index>(h)) = std::sin(2 * kPi * mains[h] * t);
    }
  }
  return d;
}

/// The magnetometer channels' samples of the design's rows: n × 3M.
Eigen::MatrixXd channels(const EpochSamples& e, const std::vector<std::size_t>& mags, const Design& d) {
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(d.rows.size()), 3 * static_cast<Eigen::Index>(mags.size()));
  for (std::size_t r = 0; r < d.rows.size(); ++r)
    for (std::size_t m = 0; m < mags.size(); ++m)
      for (int a = 0; a < 3; ++a)
        Y(static_cast<Eigen::Index>(r), 3 * static_cast<Eigen::Index>(m) + a) = e.readings[d.rows[r]][mags[m]][a];
  return Y;
}

/// Synchronous: the commanded state; samples within `settle` after a change left out, and
/// within `settle` of the epoch's start (the coil may have switched just before it). Returns
/// the frequency the coil_state column shows (two switches a period), not the option's nominal
/// one; unknown (0) with fewer than two switches in the epoch.
double commanded_wave(const EpochSamples& e, double settle, std::vector<double>& s, std::vector<bool>& keep) {
  s.assign(e.time_s.size(), 0.0);
  keep.assign(e.time_s.size(), true);
  double last_switch = e.time_s.front(), first_switch = 0.0;
  int switches = 0;
  for (std::size_t i = 0; i < e.time_s.size(); ++i) {
    if (i > 0 && e.coil_state[i] != e.coil_state[i - 1]) {
      last_switch = e.time_s[i];
      if (switches++ == 0) first_switch = last_switch;
    }
    s[i] = e.coil_state[i];
    keep[i] = e.time_s[i] - last_switch >= settle;
  }
  return switches >= 2 && last_switch > first_switch ? (switches - 1) / (2.0 * (last_switch - first_switch)) : 0.0;
}

/// The square wave and the samples kept for (f, t0): those settled since the last switch.
void square_wave(const EpochSamples& e, double f, double t0, double settle, std::vector<double>& s,
                 std::vector<bool>& keep) {
  s.assign(e.time_s.size(), 0.0);
  keep.assign(e.time_s.size(), true);
  for (std::size_t i = 0; i < e.time_s.size(); ++i) {
    s[i] = square(e.time_s[i], f, t0);
    keep[i] = since_switch(e.time_s[i], f, t0) >= settle;
  }
}

/// The residual sum of squares over all channels of the fit with the square wave (f, t0), for
/// its search: every sample kept, the current modelled as
/// settling from the previous state, s(t) = ±(1 − 2 e^{−Δt/τ}). The residual is then a
/// continuous function of the switch times (a switch between two samples moves the modelled
/// transient), and every candidate is fitted to the same samples.
double rss_settling(const EpochSamples& e, const std::vector<std::size_t>& mags, double f, double t0, double t_mid,
                    const DemodulationOptions& o) {
  std::vector<double> s(e.time_s.size());
  const std::vector<bool> keep(e.time_s.size(), true);
  for (std::size_t i = 0; i < e.time_s.size(); ++i)
    s[i] = square(e.time_s[i], f, t0) * (1.0 - 2.0 * std::exp(-since_switch(e.time_s[i], f, t0) / kSearchTau_s));
  const Design d = design(e, s, keep, t_mid, o);
  const Eigen::MatrixXd Y = channels(e, mags, d);
  const Eigen::MatrixXd B = d.X.colPivHouseholderQr().solve(Y);
  return (Y - d.X * B).squaredNorm();
}

/// The asynchronous square wave: the frequency within the tolerance and the phase that
/// explain the channels best, common to all channels (grid, then golden-section refinement).
std::pair<double, double> estimate_square_wave(const EpochSamples& e, const std::vector<std::size_t>& mags,
                                               double t_mid, const DemodulationOptions& o) {
  // Phases referred to the epoch's middle: there a frequency error moves no switch, so phase
  // and frequency are nearly independent in the fit.
  const double f0 = o.coil_frequency_hz, t_start = t_mid;
  double best_f = f0, best_t0 = t_start, best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kFrequencySteps; ++i) {
    const double f = f0 * (1.0 + o.frequency_tolerance * (2.0 * i / (kFrequencySteps - 1) - 1.0));
    // Half a period: t0 and t0 + T/2 differ only in the polarity, which the fix decides.
    for (int j = 0; j < kPhaseSteps; ++j) {
      const double t0 = t_start + 0.5 * j / (kPhaseSteps * f);
      const double v = rss_settling(e, mags, f, t0, t_mid, o);
      if (v < best) best = v, best_f = f, best_t0 = t0;
    }
  }
  // Refine phase and frequency in turn (golden sections over one grid step each side).
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  auto refine = [&](double lo, double hi, auto&& cost) {
    double a = lo, b = hi, c = b - g * (b - a), d = a + g * (b - a);
    double fc = cost(c), fd = cost(d);
    for (int k = 0; k < kRefinements; ++k) {
      if (fc < fd) b = d, d = c, fd = fc, c = b - g * (b - a), fc = cost(c);
      else a = c, c = d, fc = fd, d = a + g * (b - a), fd = cost(d);
    }
    return 0.5 * (a + b);
  };
  for (int pass = 0; pass < 4; ++pass) {
    const double step_t = 0.5 / (kPhaseSteps * best_f);
    best_t0 = refine(best_t0 - step_t, best_t0 + step_t, [&](double t0) { return rss_settling(e, mags, best_f, t0, t_mid, o); });
    const double step_f = 2.0 * o.frequency_tolerance * f0 / (kFrequencySteps - 1);
    best_f = refine(best_f - step_f, best_f + step_f, [&](double f) { return rss_settling(e, mags, f, best_t0, t_mid, o); });
  }
  return {best_f, best_t0};
}

}  // namespace

DemodulatedEpoch demodulate_epoch(const std::vector<Triad>& triads, const EpochSamples& e,
                                  const DemodulationOptions& o, const std::string& source) {
  o.validate();
  std::vector<std::size_t> mags;
  std::size_t acc = triads.size();
  for (std::size_t k = 0; k < triads.size(); ++k) {
    if (triads[k].kind == TriadKind::Accelerometer) acc = k;
    else mags.push_back(k);
  }
  if (acc == triads.size() || mags.empty()) throw ArgumentError("demodulation: an accelerometer and a magnetometer are needed");
  if (e.time_s.size() < 16 || !(e.time_s.back() > e.time_s.front()))
    throw InputError(source, e.first_line, 0, fmt::format("epoch {}: too few samples to demodulate", e.epoch));
  const double t_mid = 0.5 * (e.time_s.front() + e.time_s.back());
  DemodulatedEpoch out;
  out.epoch = e.epoch;
  out.time_s = t_mid;
  std::vector<double> s;
  std::vector<bool> keep;
  if (!e.coil_state.empty()) {
    out.frequency_hz = commanded_wave(e, o.settle_s, s, keep);
  } else {
    const auto [f, t0] = estimate_square_wave(e, mags, t_mid, o);
    square_wave(e, f, t0, o.settle_s, s, keep);
    out.frequency_hz = f, out.phase_s = t0 - e.time_s.front();
  }
  const Design d = design(e, s, keep, t_mid, o);
  const auto n = d.X.rows(), p = d.X.cols();
  if (n <= p + 2) throw InputError(source, e.first_line, 0, fmt::format("epoch {}: too few settled samples", e.epoch));
  const Eigen::MatrixXd Y = channels(e, mags, d);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(d.X);
  if (qr.rank() < p)
    throw InputError(source, e.first_line, 0,
                     fmt::format("epoch {}: the coil never switches or the log is too short for the model", e.epoch));
  const Eigen::MatrixXd B = qr.solve(Y);
  const Eigen::MatrixXd E = Y - d.X * B;
  const Eigen::MatrixXd Sigma = E.transpose() * E / static_cast<double>(n - p);
  const Eigen::MatrixXd XtX_inv = (d.X.transpose() * d.X).inverse();
  out.samples_used = static_cast<std::size_t>(n);
  out.residual_nT = std::sqrt(E.squaredNorm() / static_cast<double>(E.size()));
  out.coil_covariance = XtX_inv(d.coil_column, d.coil_column) * Sigma;
  // Earth fields: the accelerometer's mean over every sample, each magnetometer's level.
  Eigen::Vector3d acc_mean = Eigen::Vector3d::Zero(), acc_sq = Eigen::Vector3d::Zero();
  for (const auto& r : e.readings) acc_mean += r[acc], acc_sq += r[acc].cwiseAbs2();
  const double ns = static_cast<double>(e.readings.size());
  acc_mean /= ns;
  const Eigen::Vector3d acc_var = (acc_sq / ns - acc_mean.cwiseAbs2()).cwiseMax(0.0) * ns / (ns - 1);
  out.earth.assign(triads.size(), Eigen::Vector3d::Zero());
  out.earth_sigma.assign(triads.size(), 0.0);
  out.earth[acc] = acc_mean;
  out.earth_sigma[acc] = std::sqrt(acc_var.mean() / ns);
  for (std::size_t m = 0; m < mags.size(); ++m) {
    const auto c = 3 * static_cast<Eigen::Index>(m);
    out.earth[mags[m]] = B.block(0, c, 1, 3).transpose();
    out.coil.emplace_back(B.block(d.coil_column, c, 1, 3).transpose());
    out.earth_sigma[mags[m]] = std::sqrt(XtX_inv(0, 0) * Sigma.diagonal().segment(c, 3).mean());
  }
  return out;
}

void DemodulationOptions::validate() const {
  for (double f : {coil_frequency_hz, mains_hz})
    if (!(f > 0 && f <= 1e4)) throw ArgumentError("demodulation: a frequency must lie in (0, 10 000] Hz");
  if (!(frequency_tolerance >= 0 && frequency_tolerance < 0.5))
    throw ArgumentError("demodulation: the frequency tolerance must lie in [0, 0.5)");
  if (mains_harmonics < 0 || mains_harmonics > 20) throw ArgumentError("demodulation: 0 to 20 mains harmonics");
  if (!(settle_s >= 0) || !std::isfinite(settle_s)) throw ArgumentError("demodulation: the settling time must be ≥ 0 s");
}

}  // namespace hddcal
