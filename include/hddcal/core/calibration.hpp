// The result of a misalignment calibration: per triad the misalignment C_sensor_housing and
// the offset o of the sensor model `m = C_sensor_housing f_H + o` (conventions.md), with their
// covariance and the diagnostics of the fit.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <string_view>
#include <vector>

#include "hddcal/core/nonlinearity.hpp"
#include "hddcal/core/parameter_id.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/core/thermal.hpp"

namespace hddcal {

/// A step whose whitened residual norm |r|/σ exceeds this is flagged as an outlier (σ units).
/// For three Gaussian components |r|/σ > 5 has probability 1e-5 per step and triad.
constexpr double kOutlierSigma = 5.0;

/// Calibration of one triad.
struct TriadCalibration {
  Triad triad;
  /// Misalignment angles (rad): [γ azimuth, δ pitch, ε roll], C = Tz(γ) Ty(δ) Tx(ε).
  Eigen::Vector3d angles_rad = Eigen::Vector3d::Zero();
  /// Offset o in the triad's unit (mg or nT), sensor frame.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  /// Covariance of [γ, δ, ε (rad), o (unit)]; unset when not computed.
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;
  /// RMS of the fit residuals of this triad (unit), over all its components.
  double residual_rms = 0.0;
  /// Noise standard deviation per component used to weight this triad (unit).
  double noise_sigma = 0.0;
  /// Reference field estimated at this triad in the site frame W (unit): gravity [0,0,g] for
  /// the accelerometer, the Earth's field for a magnetometer. Not estimated by every method.
  std::optional<Eigen::Vector3d> field_W;

  /// Scalar calibration (sensitivities and non-orthogonality), where estimated: the
  /// lower-triangular K of the general model m = K C f_H + o (sensor_model.hpp). Unset means
  /// K = I (the sensor model of conventions.md, after a scalar calibration done elsewhere).
  std::optional<Eigen::Matrix3d> scalar_K;
  /// One standard deviation of the six free entries of K (k0..k5, row by row), where estimated.
  std::optional<Eigen::Matrix<double, 6, 1>> scalar_sigma;
  /// Per-axis non-linearity (core/nonlinearity.hpp), where the recording showed one: the
  /// general model chooses it by cross-validation (docs/model.md). Unset means linear.
  std::optional<AxisNonlinearity> nonlinearity;
  /// Thermal drift of the offset and sensitivity (core/thermal.hpp), where a thermal recording
  /// showed one (calibrate --thermal). Unset: the readings do not depend on temperature.
  std::optional<TriadThermal> thermal;
  /// The offset of this triad's static shots (unit, sensor frame), where cross-validation gave
  /// them one of their own apart from the turns' `offset` (a field that turns with the unit in
  /// one phase only: a magnetised fixture, an offset that moved; flag static_offset_apart).
  /// Reported only: the correction uses `offset`. Unset: the static shots share it.
  std::optional<Eigen::Vector3d> static_offset;

  /// C_sensor_housing: maps housing coordinates to sensor coordinates.
  Eigen::Matrix3d C_sensor_housing() const;
  /// The matrix that corrects a reading: f_H = M (m − o), M = Cᵀ K⁻¹ (Cᵀ without K).
  Eigen::Matrix3d correction_matrix() const;
  /// The corrected reading in the housing frame: f_H = Cᵀ K⁻¹ u, u = (m − o) linearised
  /// where a non-linearity was fitted (u = m − o otherwise).
  Eigen::Vector3d to_housing(const Eigen::Vector3d& m) const;
  /// The matrix that corrects a small change δm of a reading near m (an alternating coil's
  /// amplitude on the Earth's field): δf_H = D δm, D = Cᵀ K⁻¹ ∂u/∂v at v = m − o, the
  /// non-linearity's local slope, cross-coupling included (D = correction_matrix() for a
  /// linear triad).
  Eigen::Matrix3d differential_correction(const Eigen::Vector3d& m) const;
  /// Sensitivity of each sensor axis (norms of the rows of K; 1 without K).
  Eigen::Vector3d sensitivities() const;
  /// Non-orthogonality of the sensor axes (deg): the angles between the rows of K minus 90°,
  /// for the pairs xy, xz, yz (0 without K).
  Eigen::Vector3d non_orthogonality_deg() const;
  /// One standard deviation of γ, δ, ε (rad), from the covariance; unset without one.
  std::optional<Eigen::Vector3d> sigma_rad() const;
  /// One standard deviation of the offset's components (unit); unset without a covariance.
  std::optional<Eigen::Vector3d> offset_sigma() const;
};

/// What a calibration's quality flag is about.
enum class FlagCode {
  NominalAngleMismatch,  ///< "nominal_angle_mismatch": a step's estimated angle far from its nominal one
  LargeTilt,             ///< "large_tilt": the turntable's axis tilted beyond the limit
  OutlierStep,           ///< "outlier_step": a step down-weighted or rejected by the robust loss
  NotConverged,          ///< "not_converged": the solver stopped before convergence
  NonlinearNotChecked,   ///< "nonlinear_not_checked": the non-linear search was not run (older versions, beyond 100 shots)
  LargeNonOrthogonality, ///< "large_non_orthogonality": a triad's axes beyond 3° from orthogonal
  ScalarStartSphere,     ///< "scalar_start_sphere": the scalar fit started from a sphere (shots span no ellipsoid)
  RollRelativeToAccelerometer,  ///< "roll_relative_to_accelerometer": no azimuth turn; roll in the accelerometer's frame
  RobustLossOff,         ///< "robust_loss_off": cross-validation preferred least squares to the robust loss
  StaticOffsetApart,     ///< "static_offset_apart": cross-validation preferred an offset of the static shots' own
  /// "group_direction_moved": the terms chosen move a roll group's pointing beyond 3σ against
  /// the linear fit (a bias common to a group, which the held-out spread cannot see)
  GroupDirectionMoved,
  /// "terms_not_supported": such terms set aside, the whole recording not supporting them
  TermsNotSupported,
  /// "field_varied": without a base station, the residuals follow a field drift in time
  /// (estimation/field_variation.hpp); its size in nT in the message
  FieldVaried,
  Other,                 ///< a code this version does not know (read from a file): QualityFlag::other_code
};
/// The code's name in the calibration JSON ("other" for Other).
const char* to_string(FlagCode c);
std::optional<FlagCode> flag_code_from_string(std::string_view text);

/// A quality flag of a calibration: a code and a sentence.
struct QualityFlag {
  QualityFlag() = default;
  QualityFlag(FlagCode c, std::string m, std::string other = {})
      : code(c), message(std::move(m)), other_code(std::move(other)) {}
  FlagCode code = FlagCode::Other;
  std::string message;     ///< one sentence for a person
  std::string other_code;  ///< the code's text where it is Other
  /// The code as written in the calibration JSON.
  std::string name() const { return code == FlagCode::Other ? other_code : to_string(code); }
};

/// The fit at one step of the recording.
struct StepFit {
  std::size_t step = 0;           ///< index into Recording::steps
  std::optional<double> angle_deg;  ///< fitted rotation angle (roll φ or azimuth ψ), where the model has one
  double weight = 1.0;            ///< robust-loss weight of the step (smallest over its triads), 1 = full
  double residual_sigma = 0.0;    ///< largest whitened residual norm |r|/σ over its triads
  bool outlier = false;           ///< residual_sigma > kOutlierSigma
};

/// The estimator that made a calibration.
enum class Method {
  Ml,     ///< joint maximum likelihood (the default; docs/model.md)
  Paper,  ///< the paper's criteria, eqs. (3) and (6), errata fixed
};
/// The procedure model an ml calibration was fitted with.
enum class Model {
  Rotations,  ///< the paper's procedure: a level roll turn and an azimuth turn
  General,    ///< roll groups at any pointing, static shots, scalar errors
};
/// What the roll misalignments ε are relative to.
enum class RollReference {
  Housing,        ///< the housing's roll reference: a position of known roll (the azimuth turn)
  Accelerometer,  ///< no such position: ε relative to the accelerometer's (whose ε is 0)
};
/// Whether the recording determines a parameter.
enum class ParameterStatus {
  Determined,  ///< from the data, with a standard deviation
  Fixed,       ///< held by a gauge choice (a reason is given)
};

const char* to_string(Method m);
const char* to_string(Model m);
const char* to_string(RollReference r);
const char* to_string(ParameterStatus s);
/// The enum of a name written by to_string; unset for any other text.
std::optional<Method> method_from_string(std::string_view text);
std::optional<Model> model_from_string(std::string_view text);
std::optional<RollReference> roll_reference_from_string(std::string_view text);

/// What the recording determines, from the Fisher information at the solution.
struct ObservabilityItem {
  ParameterId parameter;
  std::string label;       ///< for a person: e.g. "mag1 misalignment (roll)", "acc scalar (k2)"
  ParameterStatus status = ParameterStatus::Determined;
  double sigma = 0.0;      ///< one standard deviation (rad for angles, else the unit), determined only
  std::string note;        ///< why it is fixed
};

/// How a calibration's fit went: Ceres' account of it (ceres::Solver::Summary), summed over the
/// solves of a robust fit (the paper's method: over the triads).
struct SolverSummary {
  int iterations = 0;                          ///< Levenberg–Marquardt iterations in all
  double initial_cost = 0.0, final_cost = 0.0; ///< ½ Σ r² of the whitened residuals, last solve
  std::size_t residuals = 0, parameters = 0;   ///< the problem's size
  bool converged = true;                       ///< every solve ended by convergence
  std::string termination;                     ///< the last solve's message (empty: unknown)
};

/// A base station's variation removed from a calibration's procedure (calibrate --base-station,
/// estimation/field_variation.hpp).
struct FieldVariationSummary {
  std::string source;             ///< the base station's file(s)
  std::string station;            ///< its IAGA code (or name)
  bool total_only = false;        ///< F alone: the magnitude corrected, along the field
  double declination_deg = 0.0;   ///< what turned it to magnetic north (deg east)
  double start_utc_s = 0.0;       ///< the reference epoch: the procedure's first step (s since 1970)
  double duration_s = 0.0;        ///< from the first step to the last
  double range_nT = 0.0;          ///< the largest change removed at a step (|ΔB|, or |ΔF|)
};

/// A complete calibration of a unit.
struct Calibration {
  Method method = Method::Ml;
  std::vector<TriadCalibration> triads;
  /// Tilt of the azimuth turntable's axis from the vertical, where estimated: the axis' x and
  /// y components in W, as angles (deg; asin of the unit vector's components).
  std::optional<Eigen::Vector2d> tilt_deg;
  std::vector<QualityFlag> flags;
  Model model = Model::Rotations;
  RollReference roll_reference = RollReference::Housing;
  /// Per step of the recording (parallel to Recording::steps), where the method reports it:
  /// the one store of the fitted step angles. Empty for the paper's method.
  std::vector<StepFit> step_fits;
  std::vector<ObservabilityItem> observability;  ///< where the method reports it
  SolverSummary solver;  ///< how the fit went
  /// The recording it was made from, as its JSON names it ("source"; empty: not known).
  std::string source;

  /// The thermal calibration's range and record (calibrate --thermal); unset without one.
  std::optional<ThermalCalibration> thermal;
  /// The procedure's temperature (°C: the mean of its rows' temperature_c), where it recorded
  /// one: what a calibration without thermal terms is valid at.
  std::optional<double> procedure_temperature_c;
  /// The base station's variation removed before the fit; unset without one.
  std::optional<FieldVariationSummary> field_variation;

  /// The triad of this name; throws ArgumentError if absent.
  const TriadCalibration& triad(const std::string& name) const;
  const TriadCalibration* find(const std::string& name) const;
  /// The accelerometer's calibration (the triad of kind Accelerometer); null if none.
  const TriadCalibration* accelerometer() const;
};

/// What the triads of a unit that was never calibrated may be off by, 1σ: misalignments up to
/// ±3° (HDD units as built; uniform, so 3°/√3), offsets of MEMS accelerometers and fluxgates as
/// shipped (assumed: 20 mg, 300 nT). A navigation without a calibration carries these.
inline constexpr double kUncalibratedMisalignmentSigmaRad = 3.0 / 1.7320508075688772 * 3.14159265358979323846 / 180.0;
inline constexpr double kUncalibratedAccOffsetSigma_mg = 20.0;
inline constexpr double kUncalibratedMagOffsetSigma_nT = 300.0;
/// A unit never calibrated, as a calibration: every triad aligned with no offset (its readings
/// taken as they are) and the covariance of the σ above, so that what navigates with it
/// reports the uncertainty of not knowing the unit, not that of a calibrated one.
Calibration uncalibrated_unit(const std::vector<Triad>& triads);

/// A row's readings as they would read at the thermal calibration's T_ref.
struct CompensatedReadings {
  std::vector<Eigen::Vector3d> readings;     ///< per triad (mg or nT), the row's order
  /// Per triad the covariance the thermal coefficients' uncertainty gives them (unit²), zero
  /// where the triad does not drift.
  std::vector<Eigen::Matrix3d> covariance;
  /// Per triad the factor k(ΔT) a small change of the reading (a coil's amplitude) is divided by.
  std::vector<Eigen::Vector3d> sensitivity;
  ThermalStatus status = ThermalStatus::None;
};
/// The readings (per triad of `triads`, mg or nT) of a row at `temperature_c` (°C; unset: the
/// row has none, read at T_ref) compensated with the calibration's thermal terms (`calibration`
/// may be null: the readings unchanged, status None). A calibration without thermal terms that
/// knows its procedure's temperature leaves the readings as they are but grows their covariance
/// by the assumed drift (kUncompensated*, core/thermal.hpp) times |T − T_procedure|: status
/// Uncompensated. Throws ArgumentError for a temperature
/// outside kMin/kMaxPlausibleTemperatureC.
CompensatedReadings compensate_temperature(const Calibration* calibration, const std::vector<Triad>& triads,
                                           const std::vector<Eigen::Vector3d>& readings,
                                           std::optional<double> temperature_c);

}  // namespace hddcal
