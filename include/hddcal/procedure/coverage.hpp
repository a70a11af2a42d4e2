// Coverage checks: does a recording hold what a calibration needs (the rotations, enough steps,
// full turns, finite readings), and the first guess of the step angles from the readings.
#pragma once

#include <string>
#include <vector>

#include "hddcal/core/recording.hpp"
#include "hddcal/io/plausibility.hpp"

namespace hddcal {

/// Requirements every calibration method puts on a recording.
struct CoverageOptions {
  /// Fewest steps a rotation may have.
  int min_steps = 6;
  /// Fewest steps of one roll group of the general model: it must show the roll axis in
  /// every triad (the axis is a circle's normal: three shots determine it, four check it).
  int min_group_steps = 4;
  /// Largest gap (deg) allowed between neighbouring step angles of a full turn.
  double max_gap_deg = 90.0;
  /// What a single reading may be: the readers' limits (io/plausibility.hpp), applied to every
  /// reading of a recording however it was made (read from a file, or built in memory).
  ReadOptions limits;
  /// Throws ArgumentError for fewest steps below 1, a gap outside (0, 360]° or invalid limits.
  void validate() const;
};

/// Checks that the recording has an accelerometer, at least one magnetometer and, for every
/// triad at every step, a finite reading its sensor can give within `limits`
/// (implausible_reading: the readers' own check). Throws ObservabilityError, ArgumentError.
void check_readings(const Recording& recording, const ReadOptions& limits = {});

/// Checks that the recording holds a full roll turn and a full azimuth turn, each with
/// enough steps, and an accelerometer and at least one magnetometer. Throws
/// ObservabilityError naming what is missing.
void check_coverage(const Recording& recording, const CoverageOptions& options = {});

/// The roll groups' labels (Step::group of the roll steps), in order of first appearance; one
/// empty label for a recording without a group column.
std::vector<std::string> roll_groups(const Recording& recording);
/// True when the recording holds static shots.
bool has_static_shots(const Recording& recording);

/// First guess of the step angles (rad) of one rotation from the readings alone (the nominal
/// angles are not used): the rotation of the measured vectors about the rotation axis,
/// relative to step 0. Parallel to recording.steps_of(rotation).
std::vector<double> initial_step_angles(const Recording& recording, StepKind rotation);

}  // namespace hddcal
