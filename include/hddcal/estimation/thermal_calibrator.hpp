// The thermal calibration (docs/model.md "Temperature"): a
// chamber's static shots at several temperatures, at unknown orientations in a constant but
// unknown field, fitted with the calibration of the procedure at T_ref.
//
// Per triad the shots' corrected magnitudes must be one constant F (the chamber's field or
// gravity): r_s = |Cᵀ K⁻¹ N(m_ref,s − o)| − F, m_ref,s the shot compensated with the thermal
// polynomials at its ΔT (core/thermal.hpp). The orientations drop out, so nothing else of the
// chamber needs to be known. The polynomials vanish at T_ref: the procedure's calibration at
// T_ref is kept as it is, and the thermal coefficients are conditioned on it.
//
// Their degrees (offset and sensitivity, 0 … 3, per triad) are chosen by leaving one
// temperature out: starting from none, the step (one degree more for the offset or for the
// sensitivity) that lowers the held-out mean square residual most is taken while it lowers it
// by at least ThermalOptions::min_gain. A unit that does not drift keeps none and its
// calibration is the procedure's.
#pragma once

#include <optional>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal {

struct ThermalOptions {
  /// T_ref (°C); unset: the mean of the procedure's temperature_c column (ArgumentError when it
  /// has none).
  std::optional<double> reference_c;
  /// Highest degree tried (1 … kMaxThermalDegree); the temperatures also limit it: a degree
  /// needs at least degree + 2 temperatures to be tested out of sample.
  int max_degree = kMaxThermalDegree;
  /// A degree step is taken only when it lowers the held-out mean square residual by at least
  /// this fraction (the non-linear search's rule, docs/model.md). A null term raises it by about
  /// its 3 parameters over the shots, with a scatter of the same size: on 40 simulated units
  /// that do not drift (120 triads, 7 × 20 shots) 5 % let 3 spurious terms in, 10 % none.
  double min_gain = 0.10;
  /// Shots within this of their group's first (sorted) are one temperature (°C): a ramp makes
  /// groups this wide.
  double same_temperature_c = 1.0;
  /// The prior σ of the linear coefficients, against which a term counts as determined (its σ
  /// ≤ ½ of it): offsets 0.1 mg/°C (accelerometer) and 5 nT/°C (magnetometer), sensitivities
  /// 1e-4 /°C (100 ppm/°C), the spec's largest; degree n divides them by prior_span_cⁿ⁻¹.
  double acc_offset_prior_mg_per_c = 0.1, mag_offset_prior_nT_per_c = 5.0, sensitivity_prior_per_c = 1e-4;
  double prior_span_c = 50.0;
  /// Throws ArgumentError for an option out of range.
  void validate() const;
};

/// The calibration `base` (made from `procedure`) with the thermal terms `chamber` shows: per
/// triad of `base` its TriadThermal (with covariance) where a degree was chosen, and the
/// ThermalCalibration record (T_ref, range, every term, notes) in any case. Every step of
/// `chamber` needs a temperature_c. Throws InputError (a shot without a temperature),
/// ArgumentError (options; fewer than 3 temperatures; triads `base` lacks), SolverError.
Calibration calibrate_thermal(const Calibration& base, const Recording& procedure, const Recording& chamber,
                              const ThermalOptions& options = {});

/// The mean temperature_c of a recording's steps; unset when none has one.
std::optional<double> recording_temperature(const Recording& recording);

}  // namespace hddcal
