// The field's variation during a calibration (estimation/field_variation.hpp): procedures
// simulated under the real variation of the Boulder observatory (tests/data/geomag/iaga2002,
// USGS), the most active hour of 2014-11-02 (14–15 UTC: 38 nT, mostly east: the declination
// turning) and a quiet one (05–06 UTC: 5 nT), one step a minute, 3 nT of noise per step (a unit
// that averages its readings at each step). With the record as a base station the misalignments
// are as accurate as under a constant field; without one, the active hour is flagged
// field_varied with its size, a constant field never.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/estimation/field_variation.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/io/iaga2002.hpp"
#include "hddcal/io/procedure_reader.hpp"
#include "hddcal/io/procedure_writer.hpp"
#include "hddcal/simulation/simulation.hpp"

using namespace hddcal;

namespace {

const std::filesystem::path kIaga = std::filesystem::path(HDDCAL_TEST_DATA) / "geomag" / "iaga2002";

const BaseStationRecord& boulder() {
  static const BaseStationRecord r = read_iaga2002_files({kIaga / "bou20141101vmin.min", kIaga / "bou20141102vmin.min"});
  return r;
}

/// A random unit's procedure (48 steps, one a minute from `start`, 3 nT per step) under Boulder's variation
/// (nullptr: a constant field). Boulder's declination in November 2014: 8.9° east (WMM2010 gives
/// 8.9°; the correction takes its own from the record).
Simulation procedure_at(std::uint64_t seed, const char* start, const BaseStationRecord* variation) {
  SimulationSpec spec = simulation_preset(Preset::Random, seed);
  spec.step_interval_s = 60.0;
  spec.start_utc_s = parse_iso_utc(start);
  spec.field_variation = variation;
  spec.declination_deg = 8.9;
  spec.mag_noise_nT = 3.0;
  return simulate_procedure(spec);
}

/// The largest misalignment error (deg) over every triad and angle.
double worst_error_deg(const Calibration& cal, const Simulation& sim) {
  double worst = 0.0;
  for (std::size_t k = 0; k < sim.recording.triads.size(); ++k) {
    const TriadCalibration& t = cal.triad(sim.recording.triads[k].name);
    worst = std::max(worst, rad2deg((t.angles_rad - sim.truth.parameters.angles[k]).cwiseAbs().maxCoeff()));
  }
  return worst;
}

bool flagged(const Calibration& cal) {
  return std::any_of(cal.flags.begin(), cal.flags.end(), [](const QualityFlag& f) { return f.code == FlagCode::FieldVaried; });
}

}  // namespace

// ISO 8601 in UTC: 2014-11-02T14:00:00Z is 16,376 days and 14 h after 1970-01-01 (the IAGA
// reader's own count of Boulder's samples); fractions and +00:00 read; the text written back
// reads as the same time; another zone, an hour 24, a day that does not exist are refused.
TEST(UtcTime, ReadWrittenAndRefused) {
  EXPECT_DOUBLE_EQ(parse_iso_utc("2014-11-02T14:00:00Z"), 16376.0 * 86400.0 + 14 * 3600.0);
  EXPECT_DOUBLE_EQ(parse_iso_utc("2026-05-10T14:03:27.5Z") - parse_iso_utc("2026-05-10 14:03:27+00:00"), 0.5);
  EXPECT_EQ(format_iso_utc(parse_iso_utc("2026-05-10T14:03:27.25Z")), "2026-05-10T14:03:27.250Z");
  EXPECT_DOUBLE_EQ(parse_iso_utc(format_iso_utc(1414936800.125)), 1414936800.125);
  for (const char* bad : {"2026-05-10T14:03:27+01:00", "2026-05-10T24:00:00Z", "2026-02-30T00:00:00Z", "2026-05-10T14:03Z",
                          "2026-05-10T14:03:27.Z", "2026-05-10"})
    EXPECT_THROW(parse_iso_utc(bad), ArgumentError) << bad;
  // The simulator's procedure writes each step's time, and the reader reads it back.
  const Simulation sim = procedure_at(1, "2014-11-02T14:00:00Z", nullptr);
  const Recording back = parse_procedure(recording_to_csv(sim.recording), "p.csv", {});
  ASSERT_EQ(back.steps.size(), sim.recording.steps.size());
  for (std::size_t i = 0; i < back.steps.size(); ++i) {
    ASSERT_TRUE(back.steps[i].time_utc_s);
    EXPECT_NEAR(*back.steps[i].time_utc_s, *sim.recording.steps[i].time_utc_s, 1e-3);
  }
}

// The acceptance test on 8 units in the active hour (38 nT): with the base station the worst
// misalignment error within 1.25× (+0.005°) of the same procedure's under a constant field, and
// every such calibration records what it removed (≥ 20 nT, the record's own range in these 47
// minutes); without it the calibration carries field_varied. Under a constant field and in the
// quiet hour (5 nT, half the noise of one reading) no flag.
TEST(FieldVariation, BaseStationRemovesBouldersActiveHour) {
  CalibrationOptions with;
  with.field.base_station = &boulder();
  double worst_constant = 0, worst_with = 0, worst_without = 0;
  int flagged_active = 0, flagged_constant = 0, flagged_quiet = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Simulation constant = procedure_at(seed, "2014-11-02T14:00:00Z", nullptr);
    const Simulation active = procedure_at(seed, "2014-11-02T14:00:00Z", &boulder());
    const Simulation quiet = procedure_at(seed, "2014-11-02T05:00:00Z", &boulder());
    const Calibration c0 = calibrate(constant.recording), c1 = calibrate(active.recording, with),
                      c2 = calibrate(active.recording), cq = calibrate(quiet.recording);
    const double e0 = worst_error_deg(c0, constant), e1 = worst_error_deg(c1, active), e2 = worst_error_deg(c2, active);
    std::printf("seed %d: worst error constant %.4f°, with the base station %.4f°, without %.4f°\n", static_cast<int>(seed), e0,
                e1, e2);
    EXPECT_LE(e1, 1.25 * e0 + 0.005) << seed;
    worst_constant = std::max(worst_constant, e0), worst_with = std::max(worst_with, e1), worst_without = std::max(worst_without, e2);
    ASSERT_TRUE(c1.field_variation) << seed;
    EXPECT_EQ(c1.field_variation->station, "BOU");
    EXPECT_GT(c1.field_variation->range_nT, 20.0) << seed;
    EXPECT_LT(c1.field_variation->range_nT, 60.0) << seed;
    EXPECT_FALSE(flagged(c1)) << seed;
    flagged_active += flagged(c2), flagged_constant += flagged(c0), flagged_quiet += flagged(cq);
  }
  std::printf("worst over the units: constant %.4f°, with %.4f°, without %.4f°; flagged %d active, %d constant, %d quiet\n",
              worst_constant, worst_with, worst_without, flagged_active, flagged_constant, flagged_quiet);
  EXPECT_EQ(flagged_active, 8);
  EXPECT_EQ(flagged_constant, 0);
  EXPECT_EQ(flagged_quiet, 0);
}

// The summary goes into the calibration's JSON and reads back; a procedure without times is
// refused with a base station, naming the step.
TEST(FieldVariation, SummaryRoundTripAndStepsWithoutTimes) {
  CalibrationOptions with;
  with.field.base_station = &boulder();
  const Simulation active = procedure_at(2, "2014-11-02T14:00:00Z", &boulder());
  const Calibration cal = calibrate(active.recording, with);
  const Calibration back = calibration_from_json(calibration_to_json(cal), "cal.json");
  ASSERT_TRUE(back.field_variation);
  EXPECT_EQ(back.field_variation->source, cal.field_variation->source);
  EXPECT_NEAR(back.field_variation->range_nT, cal.field_variation->range_nT, 1e-9);
  EXPECT_NEAR(back.field_variation->start_utc_s, parse_iso_utc("2014-11-02T14:00:00Z"), 1e-3);
  EXPECT_NEAR(back.field_variation->duration_s, 47 * 60.0, 1e-9);
  Recording untimed = active.recording;
  untimed.steps[3].time_utc_s.reset();
  try {
    calibrate(untimed, with);
    ADD_FAILURE() << "a step without a time was accepted";
  } catch (const ArgumentError& e) {
    EXPECT_NE(std::string(e.what()).find("has no time"), std::string::npos) << e.what();
  }
}

// The test's false alarms: 60 units under a constant field (and the preset's 10 nT of noise on
// 20 more), α 10⁻³: none flagged (expected 0.08).
TEST(FieldVariation, AConstantFieldIsNotFlagged) {
  int flags = 0;
  for (std::uint64_t seed = 101; seed <= 180; ++seed) {
    SimulationSpec spec = simulation_preset(Preset::Random, seed);
    spec.step_interval_s = 60.0;
    if (seed <= 160) spec.mag_noise_nT = 3.0;
    flags += flagged(calibrate(simulate_procedure(spec).recording));
  }
  EXPECT_EQ(flags, 0);
}
