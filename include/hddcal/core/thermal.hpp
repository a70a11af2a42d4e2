// Temperature compensation (docs/model.md "Temperature"): a
// triad's offset and sensitivity drift with its temperature T. Per axis i, ΔT = T − T_ref:
//
//   m_i = k_i(ΔT) u_i + o_i + w_i(ΔT),   k_i(ΔT) = 1 + Σ_{n=1}^{N_k} κ_{i,n} ΔTⁿ,
//                                        w_i(ΔT) = Σ_{n=1}^{N_o} ω_{i,n} ΔTⁿ,
//
// u the reading the calibration at T_ref models (K C f_H, plus its non-linearity). The reading
// a row would have had at T_ref is then m_ref = o + (m − o − w(ΔT)) ⊘ k(ΔT), and the
// calibration corrects m_ref as it corrects any reading. Misalignment and non-orthogonality are
// taken as constant (the spec's model). The polynomials have no constant term: at T_ref they
// vanish, so the calibration at T_ref is the procedure's, unchanged.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace hddcal {

/// Highest degree of a thermal polynomial (cubic: a flight controller's warm-up fit has the same).
constexpr int kMaxThermalDegree = 3;
/// Limits of a plausible sensor temperature (°C): a downhole unit's electronics are rated to
/// about 150 °C; −60 °C is below any site.
constexpr double kMinPlausibleTemperatureC = -60.0, kMaxPlausibleTemperatureC = 200.0;

/// A triad's thermal drift: offset and sensitivity polynomials per axis.
struct TriadThermal {
  int offset_degree = 0;       ///< N_o, 0 … kMaxThermalDegree (0: the offset does not drift)
  int sensitivity_degree = 0;  ///< N_k, 0 … kMaxThermalDegree
  /// ω_{i,n}: rows the axes x, y, z, column n − 1 the degree n (unit/°Cⁿ: mg or nT).
  Eigen::Matrix3d offset_coefficients = Eigen::Matrix3d::Zero();
  /// κ_{i,n} (1/°Cⁿ, dimensionless per °Cⁿ: 1e-4 = 100 ppm/°C).
  Eigen::Matrix3d sensitivity_coefficients = Eigen::Matrix3d::Zero();
  /// Covariance of the free coefficients in parameter order (parameter_count()): ω axis by axis
  /// (x: n = 1 … N_o, then y, z), then κ the same way. Empty where none was estimated.
  Eigen::MatrixXd covariance;

  bool empty() const { return offset_degree == 0 && sensitivity_degree == 0; }
  int parameter_count() const { return 3 * (offset_degree + sensitivity_degree); }
  /// w(ΔT) (unit) and k(ΔT) (dimensionless) at ΔT (°C).
  Eigen::Vector3d offset_drift(double dT) const;
  Eigen::Vector3d sensitivity_factor(double dT) const;
  /// The free coefficients in parameter order, and the inverse.
  Eigen::VectorXd parameters() const;
  void set_parameters(const Eigen::VectorXd& p);
  /// m_ref = o + (m − o − w(ΔT)) ⊘ k(ΔT): the reading `m` at ΔT as it would read at T_ref,
  /// `offset` the triad's offset o at T_ref (unit).
  Eigen::Vector3d to_reference(const Eigen::Vector3d& m, const Eigen::Vector3d& offset, double dT) const;
  /// ∂m_ref/∂p (3 × parameter_count()) at that reading: what the coefficients' covariance does
  /// to the compensated reading, Σ_ref = G Σ_p Gᵀ.
  Eigen::MatrixXd reading_jacobian(const Eigen::Vector3d& m, const Eigen::Vector3d& offset, double dT) const;
};

/// One fitted coefficient, for a person and the calibration JSON's record of what was determined.
struct ThermalTerm {
  std::string triad;     ///< "acc", "mag1", ...
  std::string quantity;  ///< "offset" or "sensitivity"
  int axis = 0;          ///< 0 x, 1 y, 2 z
  int degree = 1;        ///< n of ΔTⁿ
  double value = 0.0, sigma = 0.0;  ///< unit/°Cⁿ (offset) or 1/°Cⁿ (sensitivity)
  bool determined = true;           ///< σ ≤ ½ of the prior's (ThermalOptions)
};

/// What a thermal calibration covers.
struct ThermalCalibration {
  double reference_c = 25.0;          ///< T_ref: the procedure's temperature (°C)
  double min_c = 25.0, max_c = 25.0;  ///< the range the thermal recording covered (°C)
  std::string source;                 ///< the thermal recording's file
  int temperatures = 0;               ///< distinct temperatures in it
  std::vector<ThermalTerm> terms;     ///< every coefficient fitted, with its σ
  /// Per triad the held-out score of each degree pair tried, and what the data cannot
  /// determine, for a person.
  std::vector<std::string> notes;
};

/// The drift a triad without thermal terms is taken to have, 1σ per °C away from the
/// procedure's temperature: anywhere within the largest drifts of such sensors' data sheets
/// (offsets 0.1 mg/°C for MEMS accelerometers and 3 nT/°C for fluxgates, sensitivities
/// 100 ppm/°C; the thermal simulation's scale 1), uniformly: the bound over √3. Assumed, not
/// measured on the unit: a thermal calibration replaces it.
inline constexpr double kUniformToSigma = 0.57735026918962576;  // 1/√3
inline constexpr double kUncompensatedAccDrift_mg_per_C = 0.1 * kUniformToSigma;
inline constexpr double kUncompensatedMagDrift_nT_per_C = 3.0 * kUniformToSigma;
inline constexpr double kUncompensatedSensitivityDrift_per_C = 100e-6 * kUniformToSigma;

/// How a row's temperature was used.
enum class ThermalStatus {
  None,           ///< the calibration has no thermal terms
  Compensated,    ///< read at its temperature, within the calibrated range
  NoTemperature,  ///< the row has none: read at T_ref
  OutsideRange,   ///< compensated, but outside the range the thermal recording covered
  /// no thermal terms, the row read away from the procedure's temperature: not compensated,
  /// its covariance grown by kUncompensatedDrift* × |ΔT|
  Uncompensated,
};
/// "", "compensated", "no_temperature", "outside_range", "uncompensated" (the `thermal` column).
const char* to_string(ThermalStatus s);

}  // namespace hddcal
