// IAGA-2002 against the real Boulder files (tests/data/geomag/iaga2002: USGS, public domain):
// the header's values, the samples' count and spacing, the first row turned to true north by
// DECBAS (552.7 minutes of arc east) by hand, the files of two days joined; the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "hddcal/core/base_station.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/iaga2002.hpp"

using namespace hddcal;

namespace {
const std::filesystem::path kDir = std::filesystem::path(HDDCAL_TEST_DATA) / "geomag" / "iaga2002";
constexpr double kArcMin = std::numbers::pi / (180 * 60);
}  // namespace

TEST(Iaga2002, MinuteFileOfBoulderHdzf) {
  const BaseStationRecord r = read_iaga2002(kDir / "bou20141101vmin.min");
  EXPECT_EQ(r.code, "BOU");
  EXPECT_EQ(r.station, "Boulder");
  EXPECT_NEAR(r.latitude_deg, 40.137, 1e-9);
  EXPECT_NEAR(r.longitude_deg, 254.764 - 360, 1e-9);  // east positive, within ±180°
  EXPECT_EQ(r.reported, "HDZF");
  EXPECT_EQ(r.data_type, "variation");
  ASSERT_TRUE(r.baseline_declination_rad);
  EXPECT_NEAR(*r.baseline_declination_rad, 552.7 * kArcMin, 1e-12);
  ASSERT_EQ(r.time_s.size(), 1440u);  // one day of minutes
  EXPECT_DOUBLE_EQ(r.interval_s, 60.0);
  // 2014-11-01T00:00:00Z: 16,375 days after 1970-01-01.
  EXPECT_DOUBLE_EQ(r.time_s.front(), 16375.0 * 86400.0);
  // First row: H 20873.75, D −9.99', Z 47477.30, F 52397.33; along/across the baseline
  // (H cos D, H sin D), then turned by the baseline declination to true north.
  const double H = 20873.75, D = -9.99 * kArcMin, b = 552.7 * kArcMin;
  const double along = H * std::cos(D), across = H * std::sin(D);
  EXPECT_NEAR(r.field_NED_nT.front().x(), along * std::cos(b) - across * std::sin(b), 1e-6);
  EXPECT_NEAR(r.field_NED_nT.front().y(), along * std::sin(b) + across * std::cos(b), 1e-6);
  EXPECT_NEAR(r.field_NED_nT.front().z(), 47477.30, 1e-9);
  EXPECT_NEAR(r.total_nT.front(), 52397.33, 1e-9);
  // The horizontal magnitude is H whatever the turns.
  EXPECT_NEAR(r.field_NED_nT.front().head<2>().norm(), H, 1e-6);
}

TEST(Iaga2002, SecondFileOfBoulderHezfAndTwoDaysJoined) {
  const BaseStationRecord s = read_iaga2002(kDir / "BOU20200101vsec.sec");
  EXPECT_EQ(s.reported, "HEZF");
  EXPECT_DOUBLE_EQ(s.interval_s, 1.0);
  EXPECT_NEAR(s.field_NED_nT.front().head<2>().norm(), std::hypot(20826.85, -86.75), 1e-6);
  const BaseStationRecord two = read_iaga2002_files({kDir / "bou20141101vmin.min", kDir / "bou20141102vmin.min"});
  ASSERT_EQ(two.time_s.size(), 2880u);
  EXPECT_DOUBLE_EQ(two.time_s[1440] - two.time_s[1439], 60.0);
  // The variation over the first hour, interpolated at the half minute: as the samples say.
  const Eigen::Vector3d dv = field_variation_nT(two, two.time_s.front(), two.time_s[60] + 30.0);
  const Eigen::Vector3d want = 0.5 * (two.field_NED_nT[60] + two.field_NED_nT[61]) - two.field_NED_nT.front();
  EXPECT_NEAR((dv - want).norm(), 0.0, 1e-9);
  EXPECT_THROW(field_variation_nT(two, two.time_s.front(), two.time_s.back() + 1.0), ArgumentError);
  EXPECT_THROW(read_iaga2002_files({kDir / "bou20141102vmin.min", kDir / "bou20141101vmin.min"}), InputError);
}

TEST(Iaga2002, RefusesWhatItCannotUse) {
  const std::string head =
      " Format                 IAGA-2002                                    |\n"
      " IAGA CODE              TST                                          |\n"
      " Data Type              variation                                    |\n";
  const auto refused = [&](const std::string& body, std::size_t line, const std::string& words) {
    try {
      parse_iaga2002(head + body, "t.min");
      ADD_FAILURE() << "taken: " << body;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  const std::string cols = "DATE       TIME         DOY     TSTH      TSTD      TSTZ      TSTF   |\n";
  refused("DATE       TIME         DOY     TSTU      TSTV      TSTW      TSTF   |\n", 4, "UVW");
  refused("DATE       TIME         DOY     TSTH      TSTQ      TSTZ      TSTF   |\n", 4, "unknown element");
  refused(cols + "2014-11-01 00:00:00.000 305     20873.75     -9.99  47477.30  52397.33\n"
                 "2014-11-01 00:01:00.000 305     20873.75     -9.99  47477.30  52397.33\n"
                 "2014-11-01 00:09:00.000 305     20873.75     -9.99  47477.30  52397.33\n",
          7, "a gap");
  refused(cols + "2014-11-01 00:01:00.000 305     20873.75     -9.99  47477.30  52397.33\n"
                 "2014-11-01 00:00:00.000 305     20873.75     -9.99  47477.30  52397.33\n",
          6, "does not increase");
  refused(cols + "2014-13-01 00:00:00.000 305     20873.75     -9.99  47477.30  52397.33\n", 5, "not a date");
  // 99999 (missing) and 88888 (not recorded) are NaN; F alone is a record of F.
  const BaseStationRecord r = parse_iaga2002(
      head + cols + "2014-11-01 00:00:00.000 305  99999.00  99999.00  99999.00  52397.33\n"
                    "2014-11-01 00:01:00.000 305  88888.00  88888.00  88888.00  52398.33\n",
      "t.min");
  EXPECT_FALSE(r.has_vector());
  EXPECT_NEAR(total_variation_nT(r, r.time_s[0], r.time_s[1]), 1.0, 1e-9);
  EXPECT_THROW(field_variation_nT(r, r.time_s[0], r.time_s[1]), ArgumentError);
}
