#include "hddcal/navigation/survey/geomagnetic_model.hpp"
#include "hddcal/io/site_reference_json.hpp"

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/NormalGravity.hpp>
#include <GeographicLib/SphericalHarmonic1.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {

namespace {

/// The WMM's reference radius (m): the geomagnetic reference sphere, 6371.2 km.
constexpr double kReferenceRadiusM = 6371200.0;
/// A model is valid for five years from its epoch.
constexpr double kValidityYears = 5.0;

}  // namespace

void GeodeticSite::validate() const {
  if (!(std::abs(latitude_deg) <= 90)) throw ArgumentError("a site's latitude lies in −90…90°");
  if (!(std::abs(longitude_deg) <= 360)) throw ArgumentError("a site's longitude lies in −360…360°");
  if (!(height_m >= -11000 && height_m <= 1e6))
    throw ArgumentError("a site's height above the ellipsoid lies in −11 km … 1000 km");
}

struct GeomagneticModel::Impl {
  GeomagneticCoefficients c;
  /// GeographicLib's sine coefficients leave out the m = 0 column (N + 1 entries).
  std::vector<double> s, s_dot;
  GeographicLib::SphericalHarmonic1 harmonic;  // reads c's and s's vectors, which stay in place
};

GeomagneticModel::GeomagneticModel(GeomagneticCoefficients coefficients) {
  auto impl = std::make_shared<Impl>();
  impl->c = std::move(coefficients);
  const auto& c = impl->c;
  const auto m0 = static_cast<std::ptrdiff_t>(c.degree + 1);
  impl->s.assign(c.h.begin() + m0, c.h.end());
  impl->s_dot.assign(c.h_dot.begin() + m0, c.h_dot.end());
  impl->harmonic = GeographicLib::SphericalHarmonic1(c.g, impl->s, c.degree, c.g_dot, impl->s_dot, c.degree,
                                                     kReferenceRadiusM, GeographicLib::SphericalHarmonic1::SCHMIDT);
  impl_ = std::move(impl);
}

const GeomagneticModel& GeomagneticModel::wmm2025() {
  static const GeomagneticModel m(builtin_wmm2025());
  return m;
}

const std::string& GeomagneticModel::name() const { return impl_->c.name; }
double GeomagneticModel::valid_from() const { return impl_->c.epoch_year; }
double GeomagneticModel::valid_to() const { return impl_->c.epoch_year + kValidityYears; }
double GeomagneticModel::years_outside(double year) const {
  return std::max({valid_from() - year, year - valid_to(), 0.0});
}

FieldElements GeomagneticModel::field(const GeodeticSite& site, double year, bool extrapolate) const {
  site.validate();
  if (!std::isfinite(year)) throw ArgumentError("the date must be a finite decimal year");
  if (!extrapolate && (year < valid_from() || year > valid_to()))
    throw ArgumentError(fmt::format("{:.3f} lies outside {}'s validity ({:g}–{:g}); ask to extrapolate to use it anyway",
                                    year, name(), valid_from(), valid_to()));
  if (years_outside(year) > kMaxExtrapolationYears)
    throw ArgumentError(fmt::format("{:.3f} lies {:.1f} years outside {}'s validity ({:g}–{:g}): beyond the {:g} years a "
                                    "model's secular variation can be extrapolated",
                                    year, years_outside(year), name(), valid_from(), valid_to(), kMaxExtrapolationYears));
  // Geodetic → geocentric X, Y, Z, and M, the rotation from local east, north, up to them.
  double X = 0, Y = 0, Z = 0;
  std::vector<double> M(9);
  GeographicLib::Geocentric::WGS84().Forward(site.latitude_deg, site.longitude_deg, site.height_m, X, Y, Z, M);
  // V = a Σ (a/r)^(n+1) (g cos mλ + h sin mλ) P_nm, the coefficients at t = epoch + τ:
  // GeographicLib's sum lacks the leading a; B = −∇V.
  double gx = 0, gy = 0, gz = 0;
  impl_->harmonic(year - valid_from(), X, Y, Z, gx, gy, gz);
  const double a = kReferenceRadiusM;
  const double bx = -a * gx, by = -a * gy, bz = -a * gz;
  // Back to east, north, up: v_enu = Mᵀ v_xyz (M row-major).
  const double east = M[0] * bx + M[3] * by + M[6] * bz;
  const double north = M[1] * bx + M[4] * by + M[7] * bz;
  const double up = M[2] * bx + M[5] * by + M[8] * bz;
  FieldElements f;
  f.north_nT = north, f.east_nT = east, f.down_nT = -up;
  f.horizontal_nT = std::hypot(north, east);
  f.total_nT = std::hypot(f.horizontal_nT, f.down_nT);
  f.inclination_deg = rad2deg(std::atan2(f.down_nT, f.horizontal_nT));
  f.declination_deg = rad2deg(std::atan2(east, north));
  return f;
}

FieldElements wmm2025_uncertainty(double horizontal_nT) {
  // NOAA's WMM2025 software (GeomagnetismHeader.h) and the report's error model, 1σ.
  constexpr double kX = 137, kY = 89, kZ = 141, kH = 133, kF = 138, kI = 0.20, kDOffset = 0.26, kDCoefficient = 5417;
  FieldElements u;
  u.north_nT = kX, u.east_nT = kY, u.down_nT = kZ, u.horizontal_nT = kH, u.total_nT = kF, u.inclination_deg = kI;
  const double variable = horizontal_nT > 0 ? kDCoefficient / horizontal_nT : 180.0;
  u.declination_deg = std::min(180.0, std::hypot(kDOffset, variable));
  return u;
}

SiteReference site_reference(const GeomagneticModel& model, const GeodeticSite& site, double year, bool extrapolate) {
  const FieldElements f = model.field(site, year, extrapolate);
  FieldElements s = wmm2025_uncertainty(f.horizontal_nT);
  if (const double dt = model.years_outside(year); dt > 0) {
    // Extrapolated: the secular variation's error grows with the years outside the validity.
    const double grown_nT = kExtrapolationSigmaPerYear_nT * dt;
    s.total_nT = std::hypot(s.total_nT, grown_nT);
    s.inclination_deg = std::hypot(s.inclination_deg, rad2deg(grown_nT / std::max(f.total_nT, 1.0)));
    s.declination_deg = std::min(180.0, std::hypot(s.declination_deg, rad2deg(grown_nT / std::max(f.horizontal_nT, 1.0))));
  }
  SiteReference r;
  r.latitude_rad = deg2rad(site.latitude_deg);
  double gy = 0, gz = 0;
  GeographicLib::NormalGravity::WGS84().Gravity(site.latitude_deg, site.height_m, gy, gz);
  r.gravity_m_s2 = std::hypot(gy, gz);
  r.field_nT = f.total_nT;
  r.dip_rad = deg2rad(f.inclination_deg);
  r.declination_rad = deg2rad(f.declination_deg);
  r.field_sigma_nT = s.total_nT;
  r.dip_sigma_rad = deg2rad(s.inclination_deg);
  r.declination_sigma_rad = deg2rad(s.declination_deg);
  return r;
}

}  // namespace hddcal
