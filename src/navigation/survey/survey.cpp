#include "hddcal/navigation/survey/survey.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/pointing.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/plausibility.hpp"

namespace hddcal {

Orientation orientation_from(const Eigen::Vector3d& g, const Eigen::Vector3d& b) {
  Orientation o;
  o.pitch = std::atan2(-g[0], std::hypot(g[1], g[2]));
  o.roll = std::atan2(g[1], g[2]);
  const Eigen::Vector3d level = (Tx(o.roll) * Ty(o.pitch)).transpose() * b;
  double a = std::atan2(-level[1], level[0]);
  if (a < 0) a += 2 * kPi;
  if (a >= 2 * kPi) a = 0.0;  // −0.0…1 rounds to 2π
  o.azimuth = a;
  return o;
}

double Orientation::inclination() const { return 0.5 * kPi + pitch; }

Eigen::Matrix3d C_housing_nav(const Orientation& o) { return housing_from_nav(o.azimuth, o.pitch, o.roll); }

double dip_angle(const Eigen::Vector3d& g, const Eigen::Vector3d& b) {
  // sin(dip) = (g·b) / (|g| |b|): the field's component along down.
  return std::asin(std::clamp(g.dot(b) / (g.norm() * b.norm()), -1.0, 1.0));
}

void SurveyOptions::validate() const {
  if (reference_field_nT) check_reference_field(*reference_field_nT, "reference total field");
  if (reference_gravity_mg) check_reference_gravity(*reference_gravity_mg, "reference gravity");
  if (reference_dip_deg && !(std::abs(*reference_dip_deg) <= 90))
    throw ArgumentError("the reference dip must be a number in −90…90°");
  for (double limit : {max_field_error_nT, max_dip_error_deg, max_gravity_error_mg})
    if (!(limit >= 0) || !std::isfinite(limit)) throw ArgumentError("a survey limit must be a finite number ≥ 0");
  for (double sigma : {reference_field_sigma_nT, reference_dip_sigma_deg, reference_gravity_sigma_mg,
                       station_field_sigma_nT, station_dip_sigma_deg, station_gravity_sigma_mg, qc_sigmas})
    if (!(sigma >= 0) || !std::isfinite(sigma)) throw ArgumentError("a survey check's σ must be a finite number ≥ 0");
}

namespace {
double k_sigma_limit(double max, double k, double reference_sigma, double station_sigma) {
  return std::sqrt(max * max + k * k * (reference_sigma * reference_sigma + station_sigma * station_sigma));
}
}  // namespace

double SurveyOptions::field_limit_nT() const {
  return k_sigma_limit(max_field_error_nT, qc_sigmas, reference_field_sigma_nT, station_field_sigma_nT);
}
double SurveyOptions::dip_limit_deg() const {
  return k_sigma_limit(max_dip_error_deg, qc_sigmas, reference_dip_sigma_deg, station_dip_sigma_deg);
}
double SurveyOptions::gravity_limit_mg() const {
  return k_sigma_limit(max_gravity_error_mg, qc_sigmas, reference_gravity_sigma_mg, station_gravity_sigma_mg);
}

SurveyStation survey_station(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& readings,
                             const Calibration* cal, const SurveyOptions& options) {
  options.validate();
  if (readings.size() != triads.size()) throw ArgumentError("survey: one reading per triad is needed");
  if (!options.interference_H.empty() && options.interference_H.size() != triads.size())
    throw ArgumentError("survey: one interference correction per triad is needed");
  Eigen::Vector3d g = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> mags;
  bool have_acc = false;
  for (std::size_t k = 0; k < triads.size(); ++k) {
    Eigen::Vector3d f = cal ? cal->triad(triads[k].name).to_housing(readings[k]) : readings[k];
    if (!options.interference_H.empty()) f -= options.interference_H[k];
    if (triads[k].kind == TriadKind::Accelerometer) {
      g = f;
      have_acc = true;
    } else {
      mags.push_back(f);
      b += f;
    }
  }
  if (!have_acc || mags.empty()) throw ArgumentError("survey: an accelerometer and a magnetometer are needed");
  b /= static_cast<double>(mags.size());
  SurveyStation s;
  s.orientation = orientation_from(g, b);
  for (const auto& m : mags) s.azimuth_per_mag.push_back(orientation_from(g, m).azimuth);
  s.gravity_mg = g.norm();
  s.field_nT = b.norm();
  s.dip = dip_angle(g, b);
  if (options.reference_gravity_mg) {
    s.gravity_error_mg = s.gravity_mg - *options.reference_gravity_mg;
    s.pass &= std::abs(*s.gravity_error_mg) <= options.gravity_limit_mg();
  }
  if (options.reference_field_nT) {
    s.field_error_nT = s.field_nT - *options.reference_field_nT;
    s.pass &= std::abs(*s.field_error_nT) <= options.field_limit_nT();
  }
  if (options.reference_dip_deg) {
    s.dip_error_deg = rad2deg(s.dip) - *options.reference_dip_deg;
    s.pass &= std::abs(*s.dip_error_deg) <= options.dip_limit_deg();
  }
  return s;
}

SurveyOptions with_calibration_references(SurveyOptions o, const Calibration& calibration) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& t : calibration.triads)
    if (t.triad.kind == TriadKind::Magnetometer && t.field_W) f += *t.field_W, ++n;
  if (n > 0 && !o.reference_field_nT) {
    f /= n;
    o.reference_field_nT = f.norm();
    if (!o.reference_dip_deg) o.reference_dip_deg = rad2deg(std::atan2(f[2], std::hypot(f[0], f[1])));
  }
  if (!o.reference_gravity_mg)
    if (const auto* acc = calibration.accelerometer(); acc && acc->field_W) o.reference_gravity_mg = acc->field_W->norm();
  return o;
}

std::vector<GroupSpread> pointing_spread(const std::vector<Triad>& triads,
                                         const std::vector<std::vector<Eigen::Vector3d>>& readings,
                                         const std::vector<std::string>& group, const Calibration* calibration) {
  if (group.size() != readings.size()) throw ArgumentError("pointing_spread: one group label per row expected");
  std::vector<std::string> names;
  std::vector<std::vector<Eigen::Vector3d>> pointing;
  for (std::size_t i = 0; i < readings.size(); ++i) {
    if (group[i].empty()) continue;
    const Orientation o = survey_station(triads, readings[i], calibration).orientation;
    // [cos P cos A, cos P sin A, −sin P], as pointing_in_nav gives it from the fields.
    const Eigen::Vector3d x(std::cos(o.pitch) * std::cos(o.azimuth), std::cos(o.pitch) * std::sin(o.azimuth),
                            -std::sin(o.pitch));
    const auto it = std::find(names.begin(), names.end(), group[i]);
    if (it == names.end()) names.push_back(group[i]), pointing.push_back({x});
    else pointing[static_cast<std::size_t>(it - names.begin())].push_back(x);
  }
  std::vector<GroupSpread> out;
  for (std::size_t g = 0; g < names.size(); ++g)
    if (pointing[g].size() >= 2) out.push_back({names[g], pointing[g].size(), pointing_spread_deg(pointing[g])});
  return out;
}

std::string failed_checks(const SurveyStation& st, const SurveyOptions& o) {
  std::string out;
  const auto add = [&](const std::optional<double>& err, double limit, const std::optional<double>& ref, const char* what,
                       const char* unit) {
    if (!err || std::abs(*err) <= limit) return;
    if (!out.empty()) out += "; ";
    out += fmt::format("{} {:.4g} {} from the reference {:.6g} {} (limit {:.3g} {})", what, *err, unit, *ref, unit, limit, unit);
  };
  add(st.gravity_error_mg, o.gravity_limit_mg(), o.reference_gravity_mg, "|g|", "mg");
  add(st.field_error_nT, o.field_limit_nT(), o.reference_field_nT, "|B|", "nT");
  add(st.dip_error_deg, o.dip_limit_deg(), o.reference_dip_deg, "dip", "°");
  return out;
}

std::string check_limits_text(const SurveyOptions& o) {
  std::string limits;
  if (o.reference_gravity_mg) limits += fmt::format("|g| ±{:.3g} mg", o.gravity_limit_mg());
  if (o.reference_field_nT) limits += fmt::format("{}|B| ±{:.3g} nT", limits.empty() ? "" : ", ", o.field_limit_nT());
  if (o.reference_dip_deg) limits += fmt::format("{}dip ±{:.3g}°", limits.empty() ? "" : ", ", o.dip_limit_deg());
  return limits;
}

}  // namespace hddcal
