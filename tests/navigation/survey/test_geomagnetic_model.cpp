// The WMM2025 evaluated with GeographicLib against NOAA's twelve official test values
// (tests/data/geomag/WMM2025_TEST_VALUES.csv, from NOAA's WMM2025 release: published to 0.1 nT
// and 0.01°, so a correct evaluation is within 0.06 nT and 0.006° of every element); the
// model's validity; the error model of the WMM2025 report; the calendar's decimal year.
#include "hddcal/navigation/survey/geomagnetic_model.hpp"
#include "hddcal/io/site_reference_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "../../test_helpers.hpp"

using namespace hddcal;

TEST(GeomagneticModel, NoaaTestValuesWithinTheirRounding) {
  std::ifstream in(test::data("geomag/WMM2025_TEST_VALUES.csv"));
  std::string line;
  std::getline(in, line);  // header
  int points = 0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 11u) << line;
    const GeodeticSite site{v[2], v[3], v[1] * 1000.0};
    const FieldElements f = GeomagneticModel::wmm2025().field(site, v[0]);
    const double nT = 0.06, deg = 0.006;
    EXPECT_NEAR(f.north_nT, v[4], nT) << line;
    EXPECT_NEAR(f.east_nT, v[5], nT) << line;
    EXPECT_NEAR(f.down_nT, v[6], nT) << line;
    EXPECT_NEAR(f.horizontal_nT, v[7], nT) << line;
    EXPECT_NEAR(f.total_nT, v[8], nT) << line;
    EXPECT_NEAR(f.inclination_deg, v[9], deg) << line;
    EXPECT_NEAR(f.declination_deg, v[10], deg) << line;
    ++points;
  }
  EXPECT_EQ(points, 12);
}

TEST(GeomagneticModel, ValidityAndSites) {
  const auto& m = GeomagneticModel::wmm2025();
  EXPECT_EQ(m.name(), "WMM-2025");
  EXPECT_DOUBLE_EQ(m.valid_from(), 2025.0);
  EXPECT_DOUBLE_EQ(m.valid_to(), 2030.0);
  const GeodeticSite prague{50.08, 14.42, 300.0};
  EXPECT_THROW(m.field(prague, 2024.9), ArgumentError);
  EXPECT_THROW(m.field(prague, 2030.1), ArgumentError);
  EXPECT_NO_THROW(m.field(prague, 2030.1, true));
  // Extrapolated at most kMaxExtrapolationYears (5) outside 2025–2030, even when asked.
  EXPECT_NO_THROW(m.field(prague, 2034.9, true));
  EXPECT_THROW(m.field(prague, 2035.1, true), ArgumentError);
  EXPECT_THROW(m.field(prague, 2019.9, true), ArgumentError);
  EXPECT_THROW(m.field(prague, 9999.9, true), ArgumentError);
  // The σ grows with the years outside: 4 years at 50 nT a year, √(138² + 200²) = 243 nT.
  const SiteReference within = site_reference(m, prague, 2029.0), late = site_reference(m, prague, 2034.0, true);
  EXPECT_DOUBLE_EQ(*within.field_sigma_nT, 138.0);
  EXPECT_NEAR(*late.field_sigma_nT, std::hypot(138.0, 4 * kExtrapolationSigmaPerYear_nT), 1e-9);
  EXPECT_GT(*late.dip_sigma_rad, *within.dip_sigma_rad);
  EXPECT_GT(*late.declination_sigma_rad, *within.declination_sigma_rad);
  EXPECT_THROW(m.field({91.0, 0.0, 0.0}, 2026.0), ArgumentError);
  EXPECT_THROW(m.field({0.0, 0.0, 2e6}, 2026.0), ArgumentError);
  // Central Europe: the paper's field (≈ 48,000–49,000 nT, dip ≈ 66°), declination a few ° east.
  const FieldElements f = m.field(prague, 2026.96);
  EXPECT_GT(f.total_nT, 48000);
  EXPECT_LT(f.total_nT, 50000);
  EXPECT_NEAR(f.inclination_deg, 66.5, 1.0);
  EXPECT_GT(f.declination_deg, 3.0);
  EXPECT_LT(f.declination_deg, 7.0);
}

TEST(GeomagneticModel, ErrorModelAndDecimalYear) {
  // WMM2025 report: F 138 nT, I 0.20°, D √(0.26² + (5417/H)²): 0.33° at H = 20,000 nT and
  // growing without bound towards the magnetic poles (capped at 180°).
  const FieldElements u = wmm2025_uncertainty(20000.0);
  EXPECT_DOUBLE_EQ(u.total_nT, 138.0);
  EXPECT_DOUBLE_EQ(u.inclination_deg, 0.20);
  EXPECT_NEAR(u.declination_deg, std::hypot(0.26, 5417.0 / 20000.0), 1e-12);
  EXPECT_DOUBLE_EQ(wmm2025_uncertainty(0.0).declination_deg, 180.0);
  // The WMM software's decimal year: day of year − 1 over the year's days.
  EXPECT_DOUBLE_EQ(calendar_date(2025, 1, 1).decimal_year(), 2025.0);
  EXPECT_DOUBLE_EQ(calendar_date(2028, 12, 31).decimal_year(), 2028.0 + 365.0 / 366.0);
  EXPECT_DOUBLE_EQ(calendar_date(2026, 7, 2).decimal_year(), 2026.0 + 182.0 / 365.0);
  EXPECT_THROW(calendar_date(2026, 2, 29).decimal_year(), ArgumentError);
  EXPECT_THROW(calendar_date(2026, 13, 1).decimal_year(), ArgumentError);
  // ISO 8601 dates: the Gregorian leap rule (2000 leap, 1900 not), exactly YYYY-MM-DD
  EXPECT_DOUBLE_EQ(parse_iso_date("2000-02-29").decimal_year(), 2000.0 + 59.0 / 366.0);
  EXPECT_EQ(parse_iso_date("2026-12-19").to_string(), "2026-12-19");
  for (const char* bad : {"1900-02-29", "2025-1-01", "2025-01-011", "2025/01/01", "20a5-01-01", "", "2025-00-10"})
    EXPECT_THROW(parse_iso_date(bad), ArgumentError) << bad;
}

TEST(GeomagneticModel, SiteReferenceCarriesTheModelsSigma) {
  const SiteReference r = site_reference(GeomagneticModel::wmm2025(), {50.08, 14.42, 300.0}, 2026.96);
  const FieldElements f = GeomagneticModel::wmm2025().field({50.08, 14.42, 300.0}, 2026.96);
  EXPECT_DOUBLE_EQ(r.field_nT, f.total_nT);
  EXPECT_NEAR(rad2deg(r.dip_rad), f.inclination_deg, 1e-12);
  EXPECT_NEAR(rad2deg(r.declination_rad), f.declination_deg, 1e-12);
  ASSERT_TRUE(r.field_sigma_nT && r.dip_sigma_rad && r.declination_sigma_rad);
  EXPECT_DOUBLE_EQ(*r.field_sigma_nT, 138.0);
  EXPECT_NEAR(rad2deg(*r.declination_sigma_rad), std::hypot(0.26, 5417.0 / f.horizontal_nT), 1e-12);
  // WGS84 normal gravity: Somigliana's formula on the ellipsoid (NIMA TR8350.2, eq. 4-1), less
  // the free-air gradient 3.086e-6 s⁻² per metre of height.
  const double s2 = std::pow(std::sin(deg2rad(50.08)), 2);
  const double somigliana = 9.7803253359 * (1 + 0.00193185265241 * s2) / std::sqrt(1 - 0.00669437999013 * s2);
  EXPECT_NEAR(r.gravity_m_s2, somigliana - 300 * 3.086e-6, 2e-5);
}
