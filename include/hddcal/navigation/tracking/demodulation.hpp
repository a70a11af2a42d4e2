// Demodulation of a tracking log's epoch: per magnetometer channel one linear model of the
// samples (Zikmund & Včelák: the unit "measures the response of the magnetic field during coil
// excitation"),
//
//   y_c(t) = a_c + b_c (t − t̄) + A_c s(t) + Σ_h [p_ch cos(2π h f_m t) + q_ch sin(2π h f_m t)] + e_c(t)
//
// with a_c the Earth's field and offset at the epoch's middle t̄, b_c its drift, A_c the coil's
// field at positive current, s(t) the coil's square wave (samples within `settle_s` after a
// switch left out), f_m the mains frequency with its harmonics. One least-squares solve for
// every channel at once; the channels' residual cross-covariance Σ gives the covariance of
// the coil amplitudes, Cov(A) = [(XᵀX)⁻¹]_AA Σ: interference common to the magnetometers
// makes their errors correlated.
//
// With a `coil_state` column s(t) is the commanded state (synchronous detection). Without it
// the frequency (within ±`frequency_tolerance`) and phase of the square wave are estimated
// from the data, common to all channels; the polarity is unknown, so both signs are kept and
// the fix decides (an epoch is `ambiguous` where it cannot).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hddcal/core/recording.hpp"
#include "hddcal/io/tracking_log.hpp"

namespace hddcal {

struct DemodulationOptions {
  double coil_frequency_hz = 2.0;   ///< the square wave's frequency (Hz); nominal without coil_state
  double frequency_tolerance = 0.005;  ///< relative uncertainty of it without coil_state
  double mains_hz = 50.0;           ///< 50 or 60
  int mains_harmonics = 3;          ///< mains terms: f_m, 2 f_m, ... (those below Nyquist)
  /// Samples this long after a switch (and after the epoch's start) are left out (s). The
  /// current "settles within about 20 ms" (formats.md): to a few per cent, as an exponential of
  /// τ ≈ 5 ms does; what is left then biases the coil amplitude by ~0.1 %, more than the
  /// noise at short range (a Monte Carlo over simulated logs showed RMS error/σ 1.3 at 5–15 m).
  /// 40 ms (8 τ) keeps the bias below 1e-4 and costs 16 % of the samples at 2 Hz.
  double settle_s = 0.04;
  /// Throws ArgumentError for a frequency not > 0 (or beyond 10 kHz), a tolerance outside
  /// [0, 0.5), fewer than 0 or more than 20 mains harmonics, a settling time < 0.
  void validate() const;
};

/// One demodulated epoch: what a tracking recording's row holds, with its covariance.
struct DemodulatedEpoch {
  std::string epoch;
  double time_s = 0.0;                  ///< the epoch's middle
  std::vector<Eigen::Vector3d> earth;   ///< per triad: acc mean (mg), magnetometer level a (nT)
  std::vector<double> earth_sigma;      ///< per triad: σ per component of those
  /// Per triad a further covariance of `earth` (unit²), where one applies (the thermal
  /// coefficients', compensate_temperature); empty: none.
  std::vector<Eigen::Matrix3d> earth_covariance;
  std::vector<Eigen::Vector3d> coil;    ///< per magnetometer: the coil's field at positive current (nT)
  Eigen::MatrixXd coil_covariance;      ///< of the stacked coil fields (nT²), 3M × 3M
  /// The square wave: asynchronous, the frequency and phase estimated; synchronous, the
  /// frequency of the coil_state column's switches (0: fewer than two in the epoch).
  double frequency_hz = 0.0, phase_s = 0.0;
  std::size_t samples_used = 0;
  double residual_nT = 0.0;             ///< RMS residual over the channels
};

/// Demodulates one epoch of a log with the triads `triads` (acc first). Throws InputError
/// (at the epoch's first line) when the epoch is too short for the model.
DemodulatedEpoch demodulate_epoch(const std::vector<Triad>& triads, const EpochSamples& samples,
                                  const DemodulationOptions& options, const std::string& source);

}  // namespace hddcal
