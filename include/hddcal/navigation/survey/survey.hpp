// Survey: the unit's orientation from corrected gravity and field, and the usual survey
// quality checks (total gravity, total field, dip) against reference values.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"

namespace hddcal {

/// Orientation of the housing in N (rad): f_H = Tx(roll) Ty(pitch) Tz(azimuth) f_N.
struct Orientation {
  double azimuth = 0.0;  ///< clockwise from (magnetic) North, in [0, 2π)
  double pitch = 0.0;    ///< nose up, in [−π/2, π/2]
  double roll = 0.0;     ///< right side down, in (−π, π]
  /// The drilling inclination (rad): the angle of the housing's +x axis from the downward
  /// vertical, π/2 + pitch (formats.md, "Survey result"): 78° for a bore descending at 12°,
  /// 100° for one climbing at 10°. The one place the sign of pitch meets the vertical.
  double inclination() const;
};

/// Pitch and roll from gravity in H (the accelerometer reads the gravity vector: a level,
/// unrolled unit reads [0, 0, +g]), azimuth from the field in H (any unit). With g_H =
/// [−g sin P, g cos P sin R, g cos P cos R] and the levelled field b_L = Ty(P)ᵀ Tx(R)ᵀ b_H =
/// Tz(A) [B_h, 0, B_v]: A = atan2(−b_L,y, b_L,x).
Orientation orientation_from(const Eigen::Vector3d& gravity_H, const Eigen::Vector3d& field_H);
/// C_housing_nav for an orientation: f_H = C_housing_nav f_N.
Eigen::Matrix3d C_housing_nav(const Orientation& o);
/// Dip of the field (rad, positive down) from gravity and field in H.
double dip_angle(const Eigen::Vector3d& gravity_H, const Eigen::Vector3d& field_H);

/// Reference values and limits of the survey quality checks (the usual MWD limits).
struct SurveyOptions {
  std::optional<double> reference_field_nT, reference_dip_deg, reference_gravity_mg;
  double max_field_error_nT = 300.0;
  double max_dip_error_deg = 0.25;
  double max_gravity_error_mg = 2.5;
  /// 1σ of the references (nT, deg, mg; 0: exact) and of a station's own totals from its
  /// sensors' noise. A check allows √(max² + (k σ)²), σ² = σ_reference² + σ_station², k =
  /// `qc_sigmas`: a dip known to the WMM's 0.20° does not fail good stations against 0.25°.
  double reference_field_sigma_nT = 0.0, reference_dip_sigma_deg = 0.0, reference_gravity_sigma_mg = 0.0;
  double station_field_sigma_nT = 0.0, station_dip_sigma_deg = 0.0, station_gravity_sigma_mg = 0.0;
  double qc_sigmas = 3.0;
  /// The limits the checks apply (nT, deg, mg).
  double field_limit_nT() const;
  double dip_limit_deg() const;
  double gravity_limit_mg() const;
  /// The drill string's interference per triad (nT, housing frame, in the order of the triads;
  /// empty = none), subtracted from each reading after the calibration: a run's estimate
  /// (InterferenceEstimate::correction, navigation/interference.hpp).
  std::vector<Eigen::Vector3d> interference_H;
  /// Throws ArgumentError for a reference a sensor cannot read (a field in µT, a gravity in
  /// m/s² or g, named as such: io/plausibility.hpp), a dip outside ±90° or a negative limit.
  void validate() const;
};

/// `options` with the references it lacks taken from the calibration: the total field and dip
/// of the mean field the calibration estimated at its magnetometers (W, z down), and the
/// gravity it estimated. References already set are kept.
SurveyOptions with_calibration_references(SurveyOptions options, const Calibration& calibration);

/// One surveyed station.
struct SurveyStation {
  Orientation orientation;                 ///< from the accelerometer and the mean magnetometer
  std::vector<double> azimuth_per_mag;     ///< rad, per magnetometer
  double gravity_mg = 0.0, field_nT = 0.0, dip = 0.0;  ///< totals and dip (rad)
  std::optional<double> gravity_error_mg, field_error_nT, dip_error_deg;  ///< vs reference
  bool pass = true;                        ///< every check with a reference is within limits
};

/// What failed of a station's checks against `options`' references and limits: "" when it
/// passed, else each failed check with its value and limit joined by "; ", e.g.
/// "|B| 812 nT from the reference 48000 nT (limit 300 nT)".
std::string failed_checks(const SurveyStation& station, const SurveyOptions& options);
/// The limits the checks of `options` apply, for people: "|g| ±4.1 mg, |B| ±420 nT, dip ±0.6°"
/// (those with a reference).
std::string check_limits_text(const SurveyOptions& options);

/// Surveys one station: `readings` are the raw triad readings in the order of `triads`
/// (accelerometer first), corrected with `calibration` where given and then for the
/// interference of `options` where it has one.
SurveyStation survey_station(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& readings,
                             const Calibration* calibration, const SurveyOptions& options = {});

/// The spread of the pointing within one roll group: the metric of the CircuitPython_mag_cal
/// project (tests/data/sap6/README.md). Per shot the unit pointing vector in N from the
/// surveyed azimuth A and pitch P, [cos P cos A, cos P sin A, −sin P]; its sample standard
/// deviation per component over the group (n − 1); the norm of those, as an angle (deg).
/// A perfect calibration gives 0 (the shots of a group share their pointing).
struct GroupSpread {
  std::string group;
  std::size_t shots = 0;
  double spread_deg = 0.0;
};

/// The pointing spread of every roll group: `readings` per row (the order of `triads`),
/// `group` per row its roll group label, empty for rows of no roll group. Groups in order
/// of first appearance; groups of fewer than two shots are left out.
std::vector<GroupSpread> pointing_spread(const std::vector<Triad>& triads,
                                         const std::vector<std::vector<Eigen::Vector3d>>& readings,
                                         const std::vector<std::string>& group, const Calibration* calibration);

}  // namespace hddcal
