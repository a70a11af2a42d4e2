// Direct tests of the coverage checks (procedure/coverage.hpp): the shared example procedure
// passes, and each requirement refused by its own cause; roll groups in order of appearance.
#include "hddcal/procedure/coverage.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"
#include "../test_helpers.hpp"

namespace hddcal {
namespace {

Recording example() { return read_procedure(test::data("paper-unit.procedure.csv")); }

/// The recording without the steps `drop` selects.
template <typename Pred>
Recording without(Recording r, Pred drop) {
  r.steps.erase(std::remove_if(r.steps.begin(), r.steps.end(), drop), r.steps.end());
  return r;
}

}  // namespace

// The shared example (tests/data/paper-unit.procedure.csv: a 24-step roll turn and a 24-step
// azimuth turn) passes; each check fails on its own cause with ObservabilityError.
TEST(Coverage, EachRequirementRefusedByItsCause) {
  const Recording r = example();
  EXPECT_NO_THROW(check_coverage(r));
  // No azimuth turn.
  EXPECT_THROW(check_coverage(without(r, [](const Step& s) { return s.rotation == StepKind::Azimuth; })),
               ObservabilityError);
  // Five roll steps, fewer than the six asked.
  int kept = 0;
  EXPECT_THROW(check_coverage(without(r, [&](const Step& s) { return s.rotation == StepKind::Roll && ++kept > 5; })),
               ObservabilityError);
  // Half a turn: a gap beyond 90° between neighbouring steps.
  EXPECT_THROW(check_coverage(without(r, [](const Step& s) { return s.rotation == StepKind::Roll && s.index >= 12; })),
               ObservabilityError);
  // No magnetometer: only the accelerometer's readings left.
  Recording acc_only;
  acc_only.source = r.source;
  acc_only.triads.push_back(r.triads.front());
  for (const auto& s : r.steps) {
    Step one = s;
    one.readings.assign(1, s.readings.front());
    acc_only.steps.push_back(one);
  }
  EXPECT_THROW(check_coverage(acc_only), ObservabilityError);
  // Options out of range are refused as such.
  CoverageOptions bad;
  bad.max_gap_deg = 0.0;
  EXPECT_THROW(check_coverage(r, bad), ArgumentError);
}

// One per-reading check for the readers and for recordings built in memory: the readers'
// default limits (an accelerometer at rest reads 200–4000 mg, io/plausibility.hpp) refuse a
// reading of 5 g, named by its step; the caller's own limits are applied as given (a wider range
// takes it, a narrower one refuses the example's 1 g readings, whose |a| is ~1000 mg), and the
// message is the readers' own (implausible_reading).
TEST(Coverage, ReadingsCheckedWithTheCallersLimits) {
  Recording r = example();
  EXPECT_NO_THROW(check_readings(r));
  Recording bumped = r;
  bumped.steps[3].readings[0] = Eigen::Vector3d(0.0, 0.0, 5000.0);  // mg: 5 g
  try {
    check_readings(bumped);
    ADD_FAILURE() << "a 5 g reading taken";
  } catch (const ArgumentError& e) {
    const std::string why = implausible_reading(Eigen::Vector3d(0.0, 0.0, 5000.0), TriadKind::Accelerometer, false);
    EXPECT_EQ(why, "5000 mg is outside the 200 to 4000 mg of an accelerometer at rest");
    EXPECT_NE(std::string(e.what()).find("step 3 (roll 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
  ReadOptions wide;
  wide.max_acc_reading_mg = 6000.0;
  EXPECT_NO_THROW(check_readings(bumped, wide));
  CoverageOptions narrow;
  narrow.limits.max_acc_reading_mg = 900.0;  // below 1 g: every accelerometer reading refused
  EXPECT_THROW(check_coverage(r, narrow), ArgumentError);
  narrow.limits.max_acc_reading_mg = -1.0;  // an inverted range is refused as an option
  EXPECT_THROW(narrow.validate(), ArgumentError);
}

// roll_groups lists the groups' labels in order of first appearance, one empty label without
// a group column.
TEST(Coverage, RollGroupsInOrderOfAppearance) {
  Recording r = example();
  EXPECT_EQ(roll_groups(r), std::vector<std::string>{""});
  const std::string a = "A", b = "B";
  for (auto& s : r.steps)
    if (s.rotation == StepKind::Roll) s.group = s.index < 12 ? b : a;
  EXPECT_EQ(roll_groups(r), (std::vector<std::string>{"B", "A"}));
}

}  // namespace hddcal
