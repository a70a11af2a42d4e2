// Direct tests of readers that had none: is_tracking_log (which kind of tracking input a file
// is), the tracking truth (the shared examples' *.truth.json) and the BHA file (hddcal.bha.v1).
#include <gtest/gtest.h>

#include <random>

#include <cmath>
#include <fstream>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/bha_json.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/io/plausibility.hpp"
#include "hddcal/io/sample_log.hpp"
#include "hddcal/io/tracking_log.hpp"
#include "hddcal/io/tracking_truth.hpp"
#include "hddcal/simulation/crossing_simulation.hpp"
#include "../test_helpers.hpp"

namespace hddcal {

// A raw log (time_s, no coilK_* columns) against a recording of half-sums and half-differences
// (coil1_*, coil2_*): the two shared examples of each kind.
TEST(Readers, IsTrackingLogTellsTheTwoKinds) {
  EXPECT_TRUE(is_tracking_log(test::data("paper-unit.tracklog.csv")));
  EXPECT_TRUE(is_tracking_log(test::data("paper-unit.tracklog-async.csv")));
  EXPECT_FALSE(is_tracking_log(test::data("paper-unit.tracking.csv")));
  EXPECT_FALSE(is_tracking_log(test::data("paper-unit.procedure.csv")));
}

// The shared tracking truth: one position per epoch, the first as the file has it
// (paper-unit.tracking.truth.json, epoch 0: north 17.7912, east −17.0144, down −0.8953 m).
TEST(Readers, TrackingTruthOfTheSharedExample) {
  const auto t = read_tracking_truth(test::data("paper-unit.tracking.truth.json"));
  ASSERT_FALSE(t.empty());
  EXPECT_NEAR(t[0].x(), 17.791236490112645, 1e-12);
  EXPECT_NEAR(t[0].y(), -17.01444327138119, 1e-12);
  EXPECT_NEAR(t[0].z(), -0.8952956099252967, 1e-12);
  EXPECT_THROW(parse_tracking_truth("[{\"epoch\": 0, \"north_m\": 1}]", "t.json"), InputError);
}

// The BHA of interference.md read back (magnetometers at ±0.5 m, steel from 2.0 m ahead and
// 2.5 m behind); a file of another format or one without steel is refused naming the file.
TEST(Readers, BhaFile) {
  const BhaGeometry b = parse_bha(R"({"format": "hddcal.bha.v1", "mag_positions_m": {"mag1": 0.5, "mag2": -0.5},
                                      "steel_ahead_m": 2.0, "steel_behind_m": -2.5})",
                                  "bha.json");
  ASSERT_EQ(b.magnetometers.size(), 2u);
  EXPECT_EQ(b.magnetometers[0], "mag1");
  EXPECT_DOUBLE_EQ(b.positions_m[1], -0.5);
  ASSERT_TRUE(b.steel_ahead_m.has_value());
  EXPECT_DOUBLE_EQ(*b.steel_ahead_m, 2.0);
  EXPECT_THROW(parse_bha(R"({"format": "hddcal.bha.v2"})", "bha.json"), InputError);
  try {
    parse_bha(R"({"format": "hddcal.bha.v1", "mag_positions_m": {"mag1": 0.5}})", "x.json");
    FAIL() << "a BHA without steel accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.json"), std::string::npos) << e.what();
  }
}

// A triad's median magnitude against its unit's range (the default ReadOptions: 500–2000 mg,
// 5000–200000 nT): 1 g = 1000 mg and the Earth's ~50 µT pass; the same in g, m/s² and µT are
// named by the unit they look like (ReadOptions' documented hints), a NaN median is refused.
TEST(Readers, MedianMagnitudeNamesTheUnitItLooksLike) {
  const Triad acc{"acc", TriadKind::Accelerometer}, mag{"mag1", TriadKind::Magnetometer};
  EXPECT_EQ(implausible_median(1000.0, acc, "samples"), "");
  EXPECT_EQ(implausible_median(48000.0, mag, "readings"), "");
  EXPECT_EQ(implausible_median(1.0, acc, "samples"),
            "accelerometer 'acc' samples have a median magnitude of 1, expected 500 to 2000 mg; it looks like g");
  EXPECT_NE(implausible_median(9.81, acc, "samples").find("it looks like m/s²"), std::string::npos);
  EXPECT_NE(implausible_median(48.0, mag, "readings").find("magnetometer 'mag1' readings"), std::string::npos);
  EXPECT_NE(implausible_median(48.0, mag, "readings").find("it looks like µT"), std::string::npos);
  EXPECT_NE(implausible_median(std::nan(""), mag, "readings"), "");
  ReadOptions wide;
  wide.min_gravity_mg = 0.5;  // a caller's own limits are the ones applied
  EXPECT_EQ(implausible_median(1.0, acc, "samples", wide), "");
}

// The one sample-log reader (io/sample_log.hpp) on a log written here: the header's triads and
// columns, each row's time and readings as written; a reading no accelerometer at rest gives
// (5000 mg, the readers' limit 4000 mg) refused at its cell with check_readings and taken without
// (segment's first pass, which checks the units first); a file without time_s named by its kind.
TEST(Readers, SampleLogStreamsWhatWasWritten) {
  const auto path = std::filesystem::temp_directory_path() / "hddcal_test_sample_log.csv";
  {
    std::ofstream out(path);
    out << "time_s,acc_x,acc_y,acc_z,mag1_x,mag1_y,mag1_z,label\n"
           "0.00,1.5,-2.0,999.0,20000,-3000,45000,a\n"
           "0.01,1.0,-2.5,5000.0,20001,-3001,45001,b\n";
  }
  SampleLogOptions o;
  o.check_readings = false;
  SampleLogHeader header;
  std::vector<double> times;
  std::vector<std::vector<Eigen::Vector3d>> readings;
  std::vector<std::string> labels;
  stream_sample_log(
      path, o, [&](const SampleLogHeader& h) { header = h; },
      [&](SampleLogRow& r) {
        times.push_back(r.time_s);
        readings.push_back(r.readings);
        labels.emplace_back(r.row.fields[*header.column("label")]);
      });
  ASSERT_EQ(header.triads.size(), 2u);
  EXPECT_EQ(header.triads[0].name, "acc");
  EXPECT_EQ(header.triads[1].name, "mag1");
  EXPECT_EQ(header.time, 0u);
  EXPECT_EQ(header.triad_columns[1], (std::array<std::size_t, 3>{4, 5, 6}));
  EXPECT_FALSE(header.column("epoch").has_value());
  ASSERT_EQ(times.size(), 2u);
  EXPECT_EQ(times[1], 0.01);
  EXPECT_EQ(readings[0][0], Eigen::Vector3d(1.5, -2.0, 999.0));
  EXPECT_EQ(readings[1][1], Eigen::Vector3d(20001, -3001, 45001));
  EXPECT_EQ(labels, (std::vector<std::string>{"a", "b"}));
  o.check_readings = true;
  try {
    stream_sample_log(path, o, [](const SampleLogHeader&) {}, [](SampleLogRow&) {});
    ADD_FAILURE() << "a 5 g reading taken";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.column(), 15u) << e.what();  // acc_z of line 3, after "0.01,1.0,-2.5," (14 characters)
    EXPECT_NE(std::string(e.what()).find("5000 mg is outside the 200 to 4000 mg"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    out << "t,acc_x,acc_y,acc_z,mag1_x,mag1_y,mag1_z\n0,1,2,999,20000,3000,45000\n";
  }
  o.kind = "a tracking log";
  try {
    stream_sample_log(path, o, [](const SampleLogHeader&) {}, [](SampleLogRow&) {});
    ADD_FAILURE() << "a log without time_s taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a tracking log needs a time_s column"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

// The sample log's writer read back by its reader (a round trip): the columns it writes, each
// reading to its written decimals (half a unit of the last: 5e-4 mg or nT at 3), the epoch and
// the coil's state and moment as written.
TEST(Readers, SampleLogWriterRoundTrip) {
  SampleLogWriter::Columns c;
  c.triads = {"acc", "mag1", "mag2"};
  c.id = "epoch";
  c.coil_state = true;
  c.coil_moment = true;
  c.reading_decimals = 3;
  const SampleLogWriter w(c);
  std::string csv;
  w.header(csv);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<std::vector<Eigen::Vector3d>> written;
  for (int i = 0; i < 20; ++i) {
    std::vector<Eigen::Vector3d> r = {Eigen::Vector3d(N(rng), N(rng), 1000 + N(rng)),
                                      Eigen::Vector3d(2e4, -3e3, 4.5e4) + 100 * Eigen::Vector3d(N(rng), N(rng), N(rng)),
                                      Eigen::Vector3d(2e4, -3e3, 4.5e4) + 100 * Eigen::Vector3d(N(rng), N(rng), N(rng))};
    w.row(csv, 0.005 * i, std::to_string(i / 10), r, i % 2 ? -1 : 1, Eigen::Vector3d(0, 0, -1500.0));
    written.push_back(r);
  }
  const auto path = std::filesystem::temp_directory_path() / "hddcal_test_sample_log_writer.csv";
  std::ofstream(path) << csv;
  SampleLogHeader header;
  std::size_t n = 0;
  stream_sample_log(
      path, SampleLogOptions{}, [&](const SampleLogHeader& h) { header = h; },
      [&](SampleLogRow& r) {
        EXPECT_NEAR(r.time_s, 0.005 * static_cast<double>(n), 5e-5);
        for (std::size_t k = 0; k < 3; ++k) EXPECT_LT((r.readings[k] - written[n][k]).cwiseAbs().maxCoeff(), 5.0001e-4);
        EXPECT_EQ(r.row.fields[*header.column("epoch")], std::to_string(n / 10));
        EXPECT_EQ(r.row.fields[*header.column("coil_state")], n % 2 ? "-1" : "1");
        EXPECT_EQ(r.row.fields[*header.column("coil_m_d")], "-1500.000");
        ++n;
      });
  EXPECT_EQ(n, 20u);
  ASSERT_EQ(header.triads.size(), 3u);
  EXPECT_EQ(header.triads[2].name, "mag2");
  EXPECT_THROW(SampleLogWriter(SampleLogWriter::Columns{}), ArgumentError);  // no triads
  EXPECT_THROW(w.row(csv, 0, "0", {Eigen::Vector3d::Zero()}), ArgumentError);  // one reading for three triads
  std::filesystem::remove(path);
}

// The tracking truth's writer read back by its reader: every position to the last bit (JSON
// numbers at full precision).
TEST(Readers, TrackingTruthRoundTrip) {
  std::vector<TrackingTruthEpoch> epochs;
  for (int i = 0; i < 5; ++i)
    epochs.push_back({Eigen::Vector3d(1.0 / 3 + i, -7.123456789012345 * i, 0.1 * i), Eigen::Vector3d(0.1, 0.2, 0.3),
                      Eigen::Vector3d(0, 0, -1000)});
  const auto back = parse_tracking_truth(tracking_truth_to_json(epochs, {}), "t.json");
  ASSERT_EQ(back.size(), epochs.size());
  for (std::size_t i = 0; i < back.size(); ++i) EXPECT_EQ(back[i], epochs[i].position_N);
}

}  // namespace hddcal

// FIXES.csv written and read back (a round trip): every fix the same, its covariance to the
// last bits of its σ (written as √C_ii and read back squared: 1e-15 relative), so that a
// covariance of millimetres, the closest and best fixes', stays positive definite; md as
// written, coil σ kept.
TEST(Readers, PathFixesRoundTrip) {
  std::vector<hddcal::PathFix> fixes(3);
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    auto& f = fixes[i];
    f.md_m = 153.6 * static_cast<double>(i + 1);
    f.coil_N = Eigen::Vector3d(12.31, 150.02 + i, -0.5);
    f.coil_sigma_m = 0.02;
    f.rel_N = Eigen::Vector3d(-2.382164, 3.000123 * i, -15.000456);
    const double s = 1e-4 * std::pow(10.0, static_cast<double>(i));  // 0.1 mm to 1 cm
    Eigen::Matrix3d A;
    A << 1.0, 0.3, -0.2, 0.0, 0.9, 0.1, 0.0, 0.0, 0.5;
    f.rel_covariance_N = s * s * A * A.transpose();
  }
  const auto back = hddcal::parse_path_fixes(hddcal::path_fixes_to_csv(fixes), "roundtrip", {});
  ASSERT_EQ(back.size(), fixes.size());
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    EXPECT_EQ(back[i].md_m, fixes[i].md_m);
    EXPECT_EQ(back[i].coil_sigma_m, fixes[i].coil_sigma_m);
    EXPECT_LE((back[i].coil_N - fixes[i].coil_N).cwiseAbs().maxCoeff(), 5e-7);  // µm
    EXPECT_LE((back[i].rel_N - fixes[i].rel_N).cwiseAbs().maxCoeff(), 5e-7);
    const Eigen::Matrix3d& C = fixes[i].rel_covariance_N;
    EXPECT_LE((back[i].rel_covariance_N - C).cwiseAbs().maxCoeff(), 1e-14 * C.cwiseAbs().maxCoeff()) << i;
  }
}

// Counted once: a FIXES.csv or RANGING.csv row that repeats another (the same md and measured
// vector: one coil log listed twice) is refused at its line, naming the first.
TEST(Readers, AFixListedTwiceIsRefusedAtItsLine) {
  const std::string header =
      "md,coil_north_m,coil_east_m,coil_tvd_m,rel_north_m,rel_east_m,rel_down_m,sigma_north_m,sigma_east_m,"
      "sigma_down_m,cov_ne_m2,cov_nd_m2,cov_ed_m2\n";
  const std::string a = "153.6,150,3,0,-1.5,3,15,0.01,0.01,0.01,0,0,0\n", b = "297.6,295,3,0,-1.2,3,15,0.01,0.01,0.01,0,0,0\n";
  EXPECT_EQ(hddcal::parse_path_fixes(header + a + b, "f.csv", {}).size(), 2u);
  try {
    hddcal::parse_path_fixes(header + a + b + a, "f.csv", {});
    ADD_FAILURE() << "a repeated fix taken";
  } catch (const hddcal::InputError& e) {
    EXPECT_EQ(e.line(), 4u);
    EXPECT_NE(e.message().find("the same fix as line 2"), std::string::npos) << e.what();
  }
  const std::string rh =
      "md_a_m,md_b_m,rel_north_m,rel_east_m,rel_down_m,sigma_north_m,sigma_east_m,sigma_down_m,cov_ne_m2,cov_nd_m2,"
      "cov_ed_m2\n";
  const std::string r = "980,20,1.5,3,0.2,0.01,0.01,0.01,0,0,0\n";
  EXPECT_THROW(hddcal::parse_ranging_fixes(rh + r + r, "r.csv", {}, {}), hddcal::InputError);
}

// One units policy: each md of RANGING.csv names its unit (md_a_m, md_a_ft) or is in its bore's
// stations' units (md_a); all three read the same metres; the writer writes md_a_m, md_b_m
// whatever the stations' units, and reads back beside stations in feet unchanged.
TEST(Readers, RangingMdNamesItsUnit) {
  const std::string rest = ",1.5,3,0.2,0.01,0.01,0.01,0,0,0\n";
  const std::string cells = "sigma_north_m,sigma_east_m,sigma_down_m,cov_ne_m2,cov_nd_m2,cov_ed_m2\n";
  const hddcal::StationUnits feet{0.3048, 0.0, {}};
  const auto m = hddcal::parse_ranging_fixes("md_a_m,md_b_m,rel_north_m,rel_east_m,rel_down_m," + cells + "304.8,30.48" + rest,
                                             "r.csv", feet, feet);
  const auto ft = hddcal::parse_ranging_fixes("md_a_ft,md_b_ft,rel_north_m,rel_east_m,rel_down_m," + cells + "1000,100" + rest,
                                              "r.csv", {}, {});
  const auto stations = hddcal::parse_ranging_fixes("md_a,md_b,rel_north_m,rel_east_m,rel_down_m," + cells + "1000,100" + rest,
                                                    "r.csv", feet, feet);
  for (const auto* f : {&m, &ft, &stations}) {
    EXPECT_NEAR((*f)[0].md_a, 304.8, 1e-9);  // 1000 ft is 304.8 m exactly
    EXPECT_NEAR((*f)[0].md_b, 30.48, 1e-9);
  }
  const std::string written = hddcal::ranging_fixes_to_csv(stations);
  EXPECT_EQ(written.substr(0, written.find(',', written.find(',') + 1)), "md_a_m,md_b_m");
  const auto back = hddcal::parse_ranging_fixes(written, "r.csv", feet, feet);
  EXPECT_NEAR(back[0].md_a, 304.8, 1e-9);
  EXPECT_NEAR(back[0].md_b, 30.48, 1e-9);
}

// The simulated crossing's tool model and reference, both written through their types' writers:
// read back and written again they are the same text (a round trip), and the random terms carry
// the P1–P3 flags of random propagation (0,0,0), the systematic ones 1,0,0.
TEST(Readers, CrossingModelAndReferenceRoundTrip) {
  const hddcal::SimulatedCrossing sim = hddcal::simulate_crossing(hddcal::CrossingSpec{});
  const hddcal::ErrorModel model = hddcal::parse_error_model(sim.model_csv, "model");
  EXPECT_EQ(hddcal::error_model_to_csv(model), sim.model_csv);
  for (const auto& t : model.terms) {
    const std::string flags = t.propagation == hddcal::Propagation::Random ? ",R,0,0,0," : ",S,1,0,0,";
    const auto line = sim.model_csv.substr(sim.model_csv.find("," + t.code + ","));
    EXPECT_NE(line.substr(0, line.find('\n')).find(flags), std::string::npos) << t.code;
  }
  const hddcal::SiteReference ref = hddcal::parse_site_reference(sim.reference_json, "reference");
  hddcal::ReferenceProvenance p;
  p.model = "hddcal simulate --crossing";
  // degrees ↔ radians costs the last bit: the values compared to 1e-15 relative
  const hddcal::SiteReference back = hddcal::parse_site_reference(hddcal::site_reference_to_json(ref, p), "again");
  EXPECT_NEAR(back.field_nT, ref.field_nT, 1e-15 * ref.field_nT);
  EXPECT_NEAR(back.dip_rad, ref.dip_rad, 1e-15);
  EXPECT_NEAR(back.declination_rad, ref.declination_rad, 1e-15);
  EXPECT_NEAR(back.latitude_rad, ref.latitude_rad, 1e-15);
  EXPECT_EQ(back.gravity_m_s2, ref.gravity_m_s2);
  EXPECT_EQ(back.feet, ref.feet);
  EXPECT_EQ(back.grid_azimuth, ref.grid_azimuth);
}
