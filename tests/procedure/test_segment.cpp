// Segmentation of continuous logs against the simulator's log of the paper's procedure (100 Hz,
// dwell 3 s, smooth 1.5 s turns, per-sample noise ≈ 5 mg / 170 nT).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "estimation/estimators.hpp"
#include "hddcal/procedure/segment.hpp"
#include "hddcal/simulation/simulation.hpp"
#include "../test_helpers.hpp"

namespace hddcal {
namespace {

struct TempFile {
  std::filesystem::path path;
  explicit TempFile(const std::string& name, const std::string& text)
      : path(std::filesystem::temp_directory_path() / (name + "." + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + ".csv")) {
    std::ofstream(path, std::ios::binary) << text;
  }
  ~TempFile() { std::filesystem::remove(path); }
};

SimulationSpec paper(std::uint64_t seed) {
  SimulationSpec s = simulation_preset(Preset::Paper, seed);
  s.seed = seed;
  return s;
}

}  // namespace

// Segment + calibrate gives the calibration of the per-step recording (each step the
// exact mean of its dwell) within 1σ, every angle; 48 intervals found, labelled in order.
// Dwells of 10 s and blocks of 0.25 s: the guards and the blocks cut by the motion leave out
// about 0.75 s per dwell, so the two calibrations differ by about 0.3σ (their samples are
// 92 % the same).
TEST(Segment, SameCalibrationAsThePerStepRecording) {
  for (std::uint64_t seed : {3u, 4u}) {
    SCOPED_TRACE(seed);
    LogSpec spec;
    spec.dwell_s = 10.0;
    const SimulatedLog log = simulate_log(paper(seed), spec);
    const TempFile file("hddcal_log", log.csv);
    SegmentOptions o;
    o.window_s = 0.25;
    o.plan = parse_plan("roll:24,azimuth:24");
    const Segmentation seg = segment_log(file.path, o);
    ASSERT_EQ(seg.intervals.size(), 48u);
    EXPECT_NEAR(seg.rate_hz, 100.0, 0.01);
    const Calibration a = calibrate_ml(seg.recording), b = calibrate_ml(log.dwell_means);
    for (std::size_t k = 0; k < a.triads.size(); ++k)
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(a.triads[k].angles_rad[i], b.triads[k].angles_rad[i], b.triads[k].sigma_rad().value()[i])
            << a.triads[k].triad.name << " angle " << i;
    // The intervals' sample spread is the simulated per-sample noise (0.3 mg × √1000) within 10 %.
    const double acc_sample_sigma = 0.3 * std::sqrt(1000.0);
    for (const auto& iv : seg.intervals) EXPECT_NEAR(iv.stddev[0].norm() / std::sqrt(3.0), acc_sample_sigma, 0.1 * acc_sample_sigma);
    // Each interval lies inside its dwell (every 11.5 s, 10 s long) and keeps at least 8.5 s of
    // it. The turn's last 0.25 s moves the unit by 1° (cosine speed profile): below the noise of
    // a block, so an interval may begin up to one block early.
    for (std::size_t i = 0; i < seg.intervals.size(); ++i) {
      EXPECT_GE(seg.intervals[i].t_start_s, 11.5 * static_cast<double>(i) - o.window_s - 1e-9);
      EXPECT_LE(seg.intervals[i].t_end_s, 11.5 * static_cast<double>(i) + 10.0);
      EXPECT_GE(seg.intervals[i].t_end_s - seg.intervals[i].t_start_s, 8.5);
    }
  }
}

// Labels from a marker column give the same steps as the plan: the same labels, and readings
// within 3σ of a step's noise (0.3 mg, 10 nT) of the plan's (the marker can cut an interval a
// block shorter where the motion starts slowly).
TEST(Segment, MarkerColumnLabels) {
  const SimulatedLog log = simulate_log(paper(5), LogSpec{});
  const TempFile file("hddcal_marker", log.csv);
  SegmentOptions o;
  o.marker_column = "label";
  const Segmentation seg = segment_log(file.path, o);
  ASSERT_EQ(seg.recording.steps_of(StepKind::Roll).size(), 24u);
  ASSERT_EQ(seg.recording.steps_of(StepKind::Azimuth).size(), 24u);
  SegmentOptions p;
  p.plan = parse_plan("roll:24,azimuth:24");
  const Segmentation by_plan = segment_log(file.path, p);
  for (std::size_t i = 0; i < seg.recording.steps.size(); ++i) {
    EXPECT_EQ(seg.recording.steps[i].rotation, by_plan.recording.steps[i].rotation);
    EXPECT_EQ(seg.recording.steps[i].index, by_plan.recording.steps[i].index);
    EXPECT_LT((seg.recording.steps[i].readings[0] - by_plan.recording.steps[i].readings[0]).cwiseAbs().maxCoeff(), 3 * 0.3);
    EXPECT_LT((seg.recording.steps[i].readings[1] - by_plan.recording.steps[i].readings[1]).cwiseAbs().maxCoeff(), 3 * 10.0);
  }
}

// Bad input: a plan that does not match, time going backwards, a missing time column.
TEST(Segment, ErrorsNameTheProblem) {
  const SimulatedLog log = simulate_log(paper(6), LogSpec{});
  const TempFile file("hddcal_bad", log.csv);
  SegmentOptions o;
  o.plan = parse_plan("roll:24,azimuth:23");
  try {
    segment_log(file.path, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("found 48 static intervals, the plan has 47"), std::string::npos) << e.what();
  }
  // Line 4 (the third sample) gets time 0: earlier than line 3's.
  std::string text = log.csv;
  const std::size_t line4 = text.find('\n', text.find('\n', text.find('\n') + 1) + 1) + 1;
  text.replace(line4, text.find(',', line4) - line4, "0.0000");
  const TempFile back("hddcal_back", text);
  try {
    segment_log(back.path, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4u) << e.what();
    EXPECT_EQ(e.column(), 1u);
    EXPECT_NE(std::string(e.what()).find("does not increase"), std::string::npos);
  }
  const TempFile no_time("hddcal_notime", "t,acc_x,acc_y,acc_z,mag1_x,mag1_y,mag1_z\n0,1,2,3,4,5,6\n");
  EXPECT_THROW(segment_log(no_time.path, o), InputError);
  EXPECT_THROW(parse_plan("roll:0"), ArgumentError);
  EXPECT_THROW(parse_plan("spin:3"), ArgumentError);
}

}  // namespace hddcal
