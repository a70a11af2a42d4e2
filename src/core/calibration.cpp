#include "hddcal/core/calibration.hpp"

#include <Eigen/LU>
#include <cmath>
#include <fmt/format.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "core/enum_names.hpp"

namespace hddcal {
namespace {
constexpr detail::EnumNames<Method, 2> kMethods{{{Method::Ml, "ml"}, {Method::Paper, "paper"}}};
constexpr detail::EnumNames<Model, 2> kModels{{{Model::Rotations, "rotations"}, {Model::General, "general"}}};
constexpr detail::EnumNames<RollReference, 2> kRollReferences{
    {{RollReference::Housing, "housing"}, {RollReference::Accelerometer, "accelerometer"}}};
constexpr detail::EnumNames<ParameterStatus, 2> kStatuses{
    {{ParameterStatus::Determined, "determined"}, {ParameterStatus::Fixed, "fixed"}}};
constexpr detail::EnumNames<FlagCode, 14> kFlagCodes{{{FlagCode::NominalAngleMismatch, "nominal_angle_mismatch"},
                                                    {FlagCode::LargeTilt, "large_tilt"},
                                                    {FlagCode::OutlierStep, "outlier_step"},
                                                    {FlagCode::NotConverged, "not_converged"},
                                                    {FlagCode::NonlinearNotChecked, "nonlinear_not_checked"},
                                                    {FlagCode::LargeNonOrthogonality, "large_non_orthogonality"},
                                                    {FlagCode::ScalarStartSphere, "scalar_start_sphere"},
                                                    {FlagCode::RollRelativeToAccelerometer, "roll_relative_to_accelerometer"},
                                                    {FlagCode::RobustLossOff, "robust_loss_off"},
                                                    {FlagCode::StaticOffsetApart, "static_offset_apart"},
                                                    {FlagCode::GroupDirectionMoved, "group_direction_moved"},
                                                    {FlagCode::TermsNotSupported, "terms_not_supported"},
                                                    {FlagCode::FieldVaried, "field_varied"},
                                                    {FlagCode::Other, "other"}}};
}  // namespace

const char* to_string(FlagCode c) { return detail::enum_name(kFlagCodes, c); }
std::optional<FlagCode> flag_code_from_string(std::string_view t) { return detail::enum_from_name(kFlagCodes, t); }
const char* to_string(Method m) { return detail::enum_name(kMethods, m); }
const char* to_string(Model m) { return detail::enum_name(kModels, m); }
const char* to_string(RollReference r) { return detail::enum_name(kRollReferences, r); }
const char* to_string(ParameterStatus s) { return detail::enum_name(kStatuses, s); }
std::optional<Method> method_from_string(std::string_view t) { return detail::enum_from_name(kMethods, t); }
std::optional<Model> model_from_string(std::string_view t) { return detail::enum_from_name(kModels, t); }
std::optional<RollReference> roll_reference_from_string(std::string_view t) {
  return detail::enum_from_name(kRollReferences, t);
}

Eigen::Matrix3d TriadCalibration::C_sensor_housing() const {
  return misalignment_matrix(angles_rad[0], angles_rad[1], angles_rad[2]);
}

Eigen::Matrix3d TriadCalibration::correction_matrix() const {
  const Eigen::Matrix3d Ct = C_sensor_housing().transpose();
  return scalar_K ? Eigen::Matrix3d(Ct * scalar_K->inverse()) : Ct;
}

Eigen::Vector3d TriadCalibration::to_housing(const Eigen::Vector3d& m) const {
  const Eigen::Vector3d v = m - offset;
  return correction_matrix() * (nonlinearity ? nonlinearity->linearise(v) : v);
}

Eigen::Matrix3d TriadCalibration::differential_correction(const Eigen::Vector3d& m) const {
  if (!nonlinearity) return correction_matrix();
  return correction_matrix() * nonlinearity->jacobian(m - offset);
}

Eigen::Vector3d TriadCalibration::sensitivities() const {
  return scalar_K ? Eigen::Vector3d(scalar_K->rowwise().norm()) : Eigen::Vector3d::Ones();
}

Eigen::Vector3d TriadCalibration::non_orthogonality_deg() const {
  if (!scalar_K) return Eigen::Vector3d::Zero();
  const Eigen::Matrix3d& K = *scalar_K;
  auto angle = [&](int i, int j) {
    return rad2deg(std::acos(K.row(i).normalized().dot(K.row(j).normalized()))) - 90.0;
  };
  return {angle(0, 1), angle(0, 2), angle(1, 2)};
}

std::optional<Eigen::Vector3d> TriadCalibration::sigma_rad() const {
  if (!covariance) return std::nullopt;
  return Eigen::Vector3d(covariance->diagonal().head<3>().cwiseMax(0.0).cwiseSqrt());
}

std::optional<Eigen::Vector3d> TriadCalibration::offset_sigma() const {
  if (!covariance) return std::nullopt;
  return Eigen::Vector3d(covariance->diagonal().tail<3>().cwiseMax(0.0).cwiseSqrt());
}

Calibration uncalibrated_unit(const std::vector<Triad>& triads) {
  Calibration c;
  for (const auto& t : triads) {
    TriadCalibration tc;
    tc.triad = t;
    const double offset =
        t.kind == TriadKind::Accelerometer ? kUncalibratedAccOffsetSigma_mg : kUncalibratedMagOffsetSigma_nT;
    Eigen::Matrix<double, 6, 1> var;
    var << Eigen::Vector3d::Constant(kUncalibratedMisalignmentSigmaRad * kUncalibratedMisalignmentSigmaRad),
        Eigen::Vector3d::Constant(offset * offset);
    tc.covariance = var.asDiagonal();
    c.triads.push_back(std::move(tc));
  }
  return c;
}

const TriadCalibration* Calibration::find(const std::string& name) const {
  for (const auto& t : triads)
    if (t.triad.name == name) return &t;
  return nullptr;
}

const TriadCalibration* Calibration::accelerometer() const {
  for (const auto& t : triads)
    if (t.triad.kind == TriadKind::Accelerometer) return &t;
  return nullptr;
}

const TriadCalibration& Calibration::triad(const std::string& name) const {
  if (const auto* t = find(name)) return *t;
  throw ArgumentError("the calibration has no triad '" + name + "'");
}

}  // namespace hddcal

namespace hddcal {

CompensatedReadings compensate_temperature(const Calibration* cal, const std::vector<Triad>& triads,
                                           const std::vector<Eigen::Vector3d>& readings,
                                           std::optional<double> temperature_c) {
  if (readings.size() != triads.size()) throw ArgumentError("compensate_temperature: one reading per triad");
  CompensatedReadings out;
  out.readings = readings;
  out.covariance.assign(triads.size(), Eigen::Matrix3d::Zero());
  out.sensitivity.assign(triads.size(), Eigen::Vector3d::Ones());
  if (!cal) return out;
  if (temperature_c && !(*temperature_c >= kMinPlausibleTemperatureC && *temperature_c <= kMaxPlausibleTemperatureC))
    throw ArgumentError(fmt::format("a temperature of {:g} °C is outside {:g} … {:g} °C", *temperature_c,
                                    kMinPlausibleTemperatureC, kMaxPlausibleTemperatureC));
  if (!cal->thermal) {
    if (!cal->procedure_temperature_c || !temperature_c) return out;
    const double dT = std::abs(*temperature_c - *cal->procedure_temperature_c);
    out.status = ThermalStatus::Uncompensated;
    for (std::size_t k = 0; k < triads.size(); ++k) {
      const double offset = dT * (triads[k].kind == TriadKind::Accelerometer ? kUncompensatedAccDrift_mg_per_C
                                                                             : kUncompensatedMagDrift_nT_per_C);
      const Eigen::Vector3d scale = dT * kUncompensatedSensitivityDrift_per_C * readings[k];
      out.covariance[k] = (Eigen::Vector3d::Constant(offset * offset) + scale.cwiseAbs2()).asDiagonal();
    }
    return out;
  }
  const ThermalCalibration& range = *cal->thermal;
  out.status = !temperature_c ? ThermalStatus::NoTemperature
               : (*temperature_c < range.min_c || *temperature_c > range.max_c) ? ThermalStatus::OutsideRange
                                                                               : ThermalStatus::Compensated;
  const double dT = temperature_c ? *temperature_c - range.reference_c : 0.0;
  for (std::size_t k = 0; k < triads.size(); ++k) {
    const TriadCalibration* t = cal->find(triads[k].name);
    if (!t || !t->thermal || t->thermal->empty()) continue;
    const TriadThermal& th = *t->thermal;
    out.readings[k] = th.to_reference(readings[k], t->offset, dT);
    out.sensitivity[k] = th.sensitivity_factor(dT);
    if (th.covariance.rows() == th.parameter_count() && th.parameter_count() > 0) {
      const Eigen::MatrixXd G = th.reading_jacobian(readings[k], t->offset, dT);
      out.covariance[k] = G * th.covariance * G.transpose();
    }
  }
  return out;
}

}  // namespace hddcal
