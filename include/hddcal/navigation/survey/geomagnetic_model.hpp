// The Earth's main magnetic field at a site from a spherical-harmonic model (the World Magnetic
// Model), and the model's own uncertainty: the reference field a survey is checked and
// corrected against.
//
// Source: Chulliat et al., "The US/UK World Magnetic Model for 2025-2030: Technical Report",
// NOAA NCEI (2024): eqs. for the potential with Schmidt semi-normalised Legendre functions,
// the secular variation linear in time from the epoch, geodetic (WGS84) to geocentric
// coordinates and the field turned back to geodetic north, east, down; its error model (the
// uncertainty of each element, the declination's growing as the horizontal field falls).
// Evaluated with GeographicLib (Geocentric, SphericalHarmonic1, NormalGravity). Checked
// against NOAA's twelve test values (tests/navigation/survey/test_geomagnetic_model.cpp).
#pragma once

#include <memory>
#include <string>

#include "hddcal/core/error_model.hpp"
#include "hddcal/io/geomagnetic_coefficients.hpp"

namespace hddcal {

/// The field's elements at a point: geodetic north X, east Y, down Z (nT), the horizontal H
/// and total F (nT), the inclination (dip, positive down) and declination (east of true
/// north), deg.
struct FieldElements {
  double north_nT = 0.0, east_nT = 0.0, down_nT = 0.0, horizontal_nT = 0.0, total_nT = 0.0;
  double inclination_deg = 0.0, declination_deg = 0.0;
};

/// A place on the WGS84 ellipsoid: geodetic latitude and longitude (deg, east positive) and the
/// height above the ellipsoid (m).
struct GeodeticSite {
  double latitude_deg = 0.0, longitude_deg = 0.0, height_m = 0.0;
  /// Throws ArgumentError for a latitude outside ±90°, a longitude outside ±360°, a height
  /// outside −11 km … 1000 km (the deepest trench to the WMM's upper limit of 850 km, with room).
  void validate() const;
};

class GeomagneticModel {
 public:
  /// The model of `coefficients` (kept by the model).
  explicit GeomagneticModel(GeomagneticCoefficients coefficients);
  /// The WMM2025 compiled in.
  static const GeomagneticModel& wmm2025();

  /// The main field at `site` at `decimal_year` (e.g. 2026.5). Outside the model's validity
  /// (epoch … epoch + 5 years) ArgumentError, unless `extrapolate`; beyond
  /// kMaxExtrapolationYears outside it ArgumentError even then.
  FieldElements field(const GeodeticSite& site, double decimal_year, bool extrapolate = false) const;

  const std::string& name() const;
  double valid_from() const;  ///< decimal year, the epoch
  double valid_to() const;    ///< decimal year, epoch + 5
  /// How far `decimal_year` lies outside the validity (years; 0 within).
  double years_outside(double decimal_year) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

/// The farthest a model is extrapolated outside its validity (years): its secular variation is
/// a linear fit of five years, and beyond another five its error is that of no model at all
/// (a date of 9999 gave 572 752 nT).
inline constexpr double kMaxExtrapolationYears = 5.0;
/// The growth of the field's 1σ per year of extrapolation (nT/year, added in quadrature to the
/// error model's; dip and declination by that field over F and H): the order of the yearly
/// secular-variation change that a linear model misses, an assumption, not the model's own.
inline constexpr double kExtrapolationSigmaPerYear_nT = 50.0;

/// The WMM2025 error model, 1σ (Chulliat et al. 2024, the error model of section 3; the
/// values of NOAA's WMM2025 software): X 137, Y 89, Z 141, H 133, F 138 nT, I 0.20°, and the
/// declination √(0.26² + (5417 nT / H)²)° (capped at 180°), H the horizontal field (nT).
FieldElements wmm2025_uncertainty(double horizontal_nT);


/// The site's reference (path's REFERENCE.json, formats.md) from the model at `site` and
/// `year`: total field, dip, declination with the model's 1σ, the latitude, the normal
/// gravity of WGS84 at the site (m/s²), true azimuths, depths in m. Extrapolated, every σ
/// grows by kExtrapolationSigmaPerYear_nT per year outside the validity.
SiteReference site_reference(const GeomagneticModel& model, const GeodeticSite& site, double year,
                             bool extrapolate = false);

}  // namespace hddcal
