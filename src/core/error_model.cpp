#include "hddcal/core/error_model.hpp"

#include "hddcal/core/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <cctype>
#include <numbers>

#include "enum_names.hpp"

namespace hddcal {

namespace {
constexpr detail::EnumNames<Propagation, 4> kPropagationNames{{{Propagation::Random, "R"},
                                                               {Propagation::Systematic, "S"},
                                                               {Propagation::PerWell, "W"},
                                                               {Propagation::Global, "G"}}};
}  // namespace

const char* to_string(Propagation p) { return detail::enum_name(kPropagationNames, p); }

std::optional<double> error_model_unit_to_si(const std::string& unit) {
  std::string u = unit;
  std::transform(u.begin(), u.end(), u.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (u.empty() || u == "-" || u == "m" || u == "1/m" || u == "nt" || u == "m/s2" || u == "m/s^2" || u == "rad" ||
      u == "rad.nt" || u == "m/m")
    return 1.0;
  if (u == "ft") return 0.3048;
  if (u == "1/ft") return 1.0 / 0.3048;
  if (u == "deg" || u == "deg.nt") return std::numbers::pi / 180.0;
  if (u == "mg") return 9.80665e-3;
  // Gyro rates (OWSG Set A): in rad/hr, as EarthRate, so that their ratio is an angle.
  if (u == "deg/hr" || u == "deg/h" || u == "deg/sqr(hr)" || u == "deg/sqrt(hr)") return std::numbers::pi / 180.0;
  if (u == "rad/hr" || u == "rad/sqrt(hr)") return 1.0;
  return std::nullopt;
}

std::optional<double> error_model_unit_limit_si(const std::string& unit) {
  std::string u = unit;
  std::transform(u.begin(), u.end(), u.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  constexpr double kEarthFieldTwiceNT = 1e5, kGravity = 9.80665, kDepthM = 1000.0;
  if (u.empty() || u == "-" || u == "m/m" || u == "1/m" || u == "1/ft") return 1.0;
  if (u == "m" || u == "ft") return kDepthM;
  if (u == "nt") return kEarthFieldTwiceNT;
  if (u == "m/s2" || u == "m/s^2" || u == "mg") return kGravity;
  if (u == "rad" || u == "deg") return std::numbers::pi;
  if (u == "rad.nt" || u == "deg.nt") return std::numbers::pi * kEarthFieldTwiceNT;
  // A gyro's drift: 1000°/hr is ~70 times the Earth's rate, beyond any gyro that finds north.
  constexpr double kGyroRateRadPerHr = 1000.0 * std::numbers::pi / 180.0;
  if (u == "deg/hr" || u == "deg/h" || u == "deg/sqr(hr)" || u == "deg/sqrt(hr)" || u == "rad/hr" || u == "rad/sqrt(hr)")
    return kGyroRateRadPerHr;
  return std::nullopt;
}

const std::vector<std::string>& error_model_variables() {
  static const std::vector<std::string> names{"inc", "azt", "azm", "az", "dip", "bfield", "gfield",
                                              "md", "tvd", "incprev", "azprev", "mdprev", "lat", "tortuosity",
                                              "latitude", "xcltortuosity", "rad", "earthrate"};
  return names;
}

double course_dogleg_rad(const BoreStation& p, const BoreStation& s) {
  const double c = std::sin(p.inclination_rad) * std::sin(s.inclination_rad) * std::cos(s.azimuth_rad - p.azimuth_rad) +
                   std::cos(p.inclination_rad) * std::cos(s.inclination_rad);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

bool course_beyond_dogleg_limit(const BoreStation& p, const BoreStation& s) {
  const double course_m = s.md_m - p.md_m;
  return course_dogleg_rad(p, s) > kMaxDoglegPer30mDeg * kPi / 180.0 * std::max(course_m, kMinCourseForDoglegM) / 30.0;
}

}  // namespace hddcal
