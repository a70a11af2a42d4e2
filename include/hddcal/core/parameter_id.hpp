// Typed identity of a model parameter: what it is (quantity), whose it is (a triad, a roll
// group, a step) and which component. Estimators name their covariance columns and the
// observability report with these; strings are made from them only for people.
#pragma once

#include <string>

namespace hddcal {

/// The kinds of parameter of the calibration models (docs/model.md).
enum class Quantity {
  Misalignment,     ///< a triad's [γ azimuth, δ pitch, ε roll] (rad)
  Offset,           ///< a triad's offset o [x, y, z] (mg or nT)
  Scalar,           ///< a triad's lower-triangular K, entries k0..k5 (dimensionless)
  Field,            ///< the field in W at a triad [x, y, z] (mg for gravity, nT)
  Pointing,         ///< a roll group's pointing [inclination, azimuth] (rad)
  TurnStart,        ///< the azimuth turn's start pose [pitch, azimuth] (rad)
  TurntableTilt,    ///< the turntable tilt τ [x, y] (rad)
  StepAngle,        ///< a step's roll or azimuth angle (rad), a per-shot nuisance parameter
  StepOrientation,  ///< a static shot's orientation (tangent of a quaternion), per shot
  Nonlinearity,     ///< a triad's non-linear coefficients: c_{i,n} at nonlinear_index(i, n), e_i at cross_index(i)
  StaticOffset,     ///< a triad's offset in the static shots, where it is not the turns' [x, y, z] (mg or nT)
};

/// One scalar parameter.
struct ParameterId {
  Quantity quantity = Quantity::Misalignment;
  /// Whose: the triad (Misalignment, Offset, Scalar, Field, Nonlinearity, StaticOffset), the roll group (Pointing), the
  /// step (StepAngle, StepOrientation); −1 for the unit's own (TurnStart, TurntableTilt).
  int owner = -1;
  int component = 0;  ///< within the quantity, as listed above

  bool operator==(const ParameterId&) const = default;
};

/// True for quantities stored in radians (and reported in degrees).
constexpr bool is_angle(Quantity q) {
  return q == Quantity::Misalignment || q == Quantity::Pointing || q == Quantity::TurnStart ||
         q == Quantity::TurntableTilt || q == Quantity::StepAngle;
}
/// True for the per-shot parameters that the estimators eliminate and do not report.
constexpr bool is_per_shot(Quantity q) { return q == Quantity::StepAngle || q == Quantity::StepOrientation; }

/// The name of a quantity ("misalignment", "offset", ...).
const char* to_string(Quantity q);
/// The name of a component ("azimuth", "x", "k3", ...).
std::string component_name(Quantity q, int component);

}  // namespace hddcal
