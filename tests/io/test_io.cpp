// The procedure reader against every rule of formats.md, and its errors.
#include <gtest/gtest.h>

#include <fstream>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/atomic_output.hpp"
#include "hddcal/core/rotation.hpp"
#include "../test_helpers.hpp"

using namespace hddcal;

namespace {

const std::string kHeader = "rotation,step,angle_deg,acc_x,acc_y,acc_z,mag1_x,mag1_y,mag1_z\n";
const std::string kRow0 = "roll,0,0,1,2,1000,10,20000,44000\n";
const std::string kRow1 = "roll,1,15,3,4,999,11,20001,44001\n";

InputError parse_error(const std::string& text) {
  try {
    parse_procedure(text, "x.csv");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", 0, 0, "");
}

}  // namespace

TEST(ProcedureReader, ReadsTheSharedExample) {
  const Recording r = read_procedure(test::data("paper-unit.procedure.csv"));
  ASSERT_EQ(r.triads.size(), 3u);
  EXPECT_EQ(r.triads[0].name, "acc");
  EXPECT_EQ(r.triads[2].name, "mag2");
  EXPECT_EQ(r.steps_of(StepKind::Roll).size(), 24u);
  EXPECT_EQ(r.steps_of(StepKind::Azimuth).size(), 24u);
  // First data row of the file (line 2): acc_x = 8.042334.
  EXPECT_DOUBLE_EQ(r.steps[0].readings[0][0], 8.042334);
  EXPECT_EQ(r.steps[0].line, 2u);
}

TEST(ProcedureReader, CommentsCrlfBomAnyOrderExtraColumnsUnsorted) {
  const std::string text =
      "\xEF\xBB\xBF# unit SN-1\r\n"
      "temp_c,mag1_z,mag1_y,mag1_x,acc_z,acc_y,acc_x,angle_deg,step,rotation,time_s\r\n"
      "# a comment\r\n"
      "21.5,44001,20001,11,999,4,3,15,1,roll,12.5\r\n"
      "21.4,44000,20000,10,1000,2,1,,0,roll,\r\n";
  const Recording r = parse_procedure(text, "x.csv");
  ASSERT_EQ(r.steps.size(), 2u);
  EXPECT_EQ(r.steps[0].index, 0);  // sorted
  EXPECT_FALSE(r.steps[0].nominal_deg.has_value());
  EXPECT_DOUBLE_EQ(*r.steps[1].nominal_deg, 15.0);
  EXPECT_DOUBLE_EQ(*r.steps[1].time_s, 12.5);
  EXPECT_DOUBLE_EQ(r.steps[0].readings[0][2], 1000.0);
  EXPECT_DOUBLE_EQ(r.steps[1].readings[1][0], 11.0);
  EXPECT_EQ(r.steps[1].line, 4u);
}

TEST(ProcedureReader, OneToManyMagnetometersInNumericOrder) {
  std::string text = "rotation,step,acc_x,acc_y,acc_z,mag10_x,mag10_y,mag10_z,mag2_x,mag2_y,mag2_z,mag1_x,mag1_y,mag1_z\n";
  text += "azimuth,0,0,0,1000,10,20000,44000,2,20000,44000,1,20000,44000\n";
  const Recording r = parse_procedure(text, "x.csv");
  ASSERT_EQ(r.triads.size(), 4u);
  EXPECT_EQ(r.triads[1].name, "mag1");
  EXPECT_EQ(r.triads[2].name, "mag2");
  EXPECT_EQ(r.triads[3].name, "mag10");
  EXPECT_DOUBLE_EQ(r.steps[0].readings[3][0], 10.0);
}

struct BadCase {
  const char* name;
  std::string text;
  std::size_t line, column;
  const char* words;
};

TEST(ProcedureReader, BadInputNamesLineColumnAndProblem) {
  const std::vector<BadCase> cases = {
      {"empty", "", 1, 1, "empty"},
      {"header only", kHeader, 1, 1, "no data rows"},
      {"missing column", "rotation,step,acc_x,acc_y,mag1_x,mag1_y,mag1_z\nroll,0,1,2,3,4,5\n", 1, 21, "acc_z"},
      {"no magnetometer", "rotation,step,acc_x,acc_y,acc_z\nroll,0,1,2,3\n", 1, 1, "magnetometer"},
      {"non-numeric", kHeader + "roll,0,0,1,abc,1000,10,20000,44000\n", 2, 12, "not a number"},
      {"nan", kHeader + "roll,0,0,1,2,nan,10,20000,44000\n", 2, 14, "not a finite number"},
      {"inf", kHeader + "roll,0,0,1,2,1000,inf,20000,44000\n", 2, 19, "not a finite number"},
      {"too many fields", kHeader + "roll,0,0,1,2,1000,10,20000,44000,7\n", 2, 34, "expected 9 fields"},
      {"too few fields", kHeader + "roll,0,0,1,2,1000,10,20000\n", 2, 27, "found 8"},
      {"unknown rotation", kHeader + "pitch,0,0,1,2,1000,10,20000,44000\n", 2, 1, "unknown rotation 'pitch'"},
      {"duplicate step", kHeader + kRow0 + kRow1 + "roll,1,30,1,2,1000,10,20000,44000\n", 4, 6, "duplicate step 1"},
      {"bad step", kHeader + "roll,1.5,0,1,2,1000,10,20000,44000\n", 2, 6, "integer"},
      {"acc in g", kHeader + "roll,0,0,0.001,0.002,1.0,10,20000,44000\n", 2, 10, "looks like g"},
      {"mag in uT", kHeader + "roll,0,0,1,2,1000,0.1,20,44\n", 2, 19, "looks like µT"},
      {"binary", std::string("rotation,step\n\x01\x02\x00\xff", 18), 2, 1, "control byte"},
      {"empty value", kHeader + "roll,0,0,1,,1000,10,20000,44000\n", 2, 12, "empty value"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const InputError e = parse_error(c.text);
    EXPECT_EQ(e.file(), "x.csv");
    EXPECT_EQ(e.line(), c.line);
    EXPECT_EQ(e.column(), c.column);
    EXPECT_NE(e.message().find(c.words), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);  // one line
  }
}

TEST(ProcedureReader, UnreadablePath) {
  try {
    read_procedure("/nonexistent/dir/x.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/dir/x.csv");
    EXPECT_NE(e.message().find("cannot read"), std::string::npos);
  }
}

TEST(CalibrationJson, RoundTrip) {
  Calibration cal;
  cal.method = Method::Ml;
  TriadCalibration t;
  t.triad = {"acc", TriadKind::Accelerometer};
  t.angles_rad = {-0.04, 0.002, 0.001};
  t.offset = {10.5, -3.0, 4.25};
  t.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-8;
  cal.triads.push_back(t);
  t.triad = {"mag1", TriadKind::Magnetometer};
  t.angles_rad = {0.01, 0.017, -0.05};
  t.static_offset = Eigen::Vector3d(-312.5, 13.0, 625.25);  // the static shots' own (nT)
  cal.triads.push_back(t);
  const std::string json = calibration_to_json(cal);
  const auto j = nlohmann::json::parse(json);
  EXPECT_EQ(j["format"], "hddcal.calibration.v1");
  EXPECT_NEAR(j["sensors"]["acc"]["misalignment_deg"]["azimuth"].get<double>(), -0.04 * 180 / kPi, 1e-12);
  EXPECT_NEAR(j["sensors"]["acc"]["sigma_deg"]["pitch"].get<double>(), 1e-4 * 180 / kPi, 1e-12);
  EXPECT_EQ(j["sensors"]["mag1"]["unit"], "nT");
  const Calibration back = calibration_from_json(json, "c.json");
  ASSERT_EQ(back.triads.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR((back.triads[k].angles_rad - cal.triads[k].angles_rad).norm(), 0.0, 1e-15);
    EXPECT_NEAR((back.triads[k].offset - cal.triads[k].offset).norm(), 0.0, 1e-12);
    EXPECT_NEAR((*back.triads[k].covariance - *cal.triads[k].covariance).norm(), 0.0, 1e-20);
  }
  EXPECT_FALSE(back.triads[0].static_offset);
  ASSERT_TRUE(back.triads[1].static_offset);
  EXPECT_NEAR((*back.triads[1].static_offset - *cal.triads[1].static_offset).norm(), 0.0, 1e-12);
  EXPECT_EQ(j["sensors"]["mag1"]["static_offset"][2].get<double>(), 625.25);
}

TEST(AtomicWrite, FailureLeavesExistingFileUntouched) {
  const auto dir = std::filesystem::temp_directory_path() / "hddcal_atomic_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / "out.json";
  write_file_atomic(path, "first");
  EXPECT_THROW(write_file_atomic(dir / "missing" / "out.json", "x"), InputError);
  write_file_atomic(path, "second");
  std::ifstream in(path);
  std::string s((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(s, "second");
  std::filesystem::remove_all(dir);
}

namespace {
std::string text_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}
}  // namespace

TEST(AtomicWrite, ARenameThatFailsPutsBackEveryOldFileWithOrWithoutHardLinks) {
  // Three outputs, two of them there before; the third rename fails (a full disk). With hard
  // links (the old files kept as links) and without (as on a file system that has none: kept
  // as copies), every target ends as it was and no temporary stays behind.
  for (const bool no_links : {false, true}) {
    const auto dir = std::filesystem::temp_directory_path() / ("hddcal_atomic_faults_" + std::to_string(no_links));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    write_file_atomic(dir / "a.csv", "old a");
    write_file_atomic(dir / "b.csv", "old b");
    detail::atomic_write_faults() = {no_links, 2};
    EXPECT_THROW(write_files_atomic({{dir / "a.csv", "new a"}, {dir / "b.csv", "new b"}, {dir / "c.csv", "new c"}}),
                 InputError);
    detail::atomic_write_faults() = {};
    EXPECT_EQ(text_of(dir / "a.csv"), "old a") << no_links;
    EXPECT_EQ(text_of(dir / "b.csv"), "old b") << no_links;
    EXPECT_FALSE(std::filesystem::exists(dir / "c.csv")) << no_links;
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 2) << "a temporary left behind";
    // Without the fault, the same call replaces them all (through the copies' path too).
    detail::atomic_write_faults() = {no_links, std::nullopt};
    write_files_atomic({{dir / "a.csv", "new a"}, {dir / "b.csv", "new b"}, {dir / "c.csv", "new c"}});
    detail::atomic_write_faults() = {};
    EXPECT_EQ(text_of(dir / "a.csv") + text_of(dir / "b.csv") + text_of(dir / "c.csv"), "new anew bnew c");
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 3);
    std::filesystem::remove_all(dir);
  }
}

TEST(AtomicWrite, WhatTheLastStepThrowsLeavesTheTargetsAndNoTemporary) {
  // A store that must commit with the files (calibrate --unit) throws: nothing is replaced.
  const auto dir = std::filesystem::temp_directory_path() / "hddcal_atomic_proceed";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "cal.json", "old");
  EXPECT_THROW(write_files_atomic({{dir / "cal.json", "new"}, {dir / "r.html", "new"}},
                                  []() -> bool { throw InconsistentError("the store failed"); }),
               InconsistentError);
  EXPECT_EQ(text_of(dir / "cal.json"), "old");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
  std::filesystem::remove_all(dir);
}
