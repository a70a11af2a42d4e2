// The crossing while it is drilled (docs/steer.md): a job folder that grows (stations appended
// to the stations recording, coil logs appearing, JOB.json's coils and utilities added), taken
// in as it changes, and what the driller steers by.
//
// Each refresh looks at the job's files (their sizes and times). When one changed it takes a
// snapshot of them into a folder of its own, each recording cut after its last complete line
// (a row still being written waits for the rest), listing only the coils the bore has reached
// whose log is there. What it does with the snapshot:
//   - rows appended to the stations and coils appended to the list, nothing else changed: the
//     state is taken on (extend_job): the new rows surveyed and the new coils located with the
//     calibration, the interference estimate and the tool model held, the path conditioned on
//     every fix once;
//   - anything else changed (JOB.json's other keys, a row rewritten, a coil's log replaced, the
//     plan, a utility): the job is run on the snapshot (run_job), the unit's calibration kept
//     while its procedure does not change.
// What the held estimates leave out of the new rows is taken back by a refit: once the stations
// or the fixes have grown by a tenth since the last job run (RefitPolicy), the job is run again
// on a copy of the snapshot in the background, and its result, taken on to the rows that
// arrived meanwhile, becomes the state; the screen keeps following the stations while it runs.
// An input that cannot be used (a malformed row, a coil log that does not fit) is said in
// `error()` with the time it was seen, and the last good state stays: a refresh never throws
// for an input.
//
// What the screen shows (SteerPicture) comes from the job's fused path: the bit projected from
// the last station along its direction by the sensor-to-bit distance, one rod ahead at the
// current curvature (the last course's turn continued), each against the plan with the 95 %
// band; the constant-curvature turn from the bit back onto the plan a rejoin distance ahead
// (toolface, dogleg per 30 m, the rods it takes); and every utility's least separation factor
// with its action level (ISCWSA's, from the survey's own uncertainty: never the fused path's
// narrower one).
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/job/job.hpp"
#include "hddcal/navigation/borepath/separation.hpp"

namespace hddcal {

namespace detail {
struct LiveRunInputs;
}

struct LiveJobOptions {
  JobOptions job;
  double bit_offset_m = 0.0;    ///< the bit ahead of the sensors along the hole (m)
  double rod_length_m = 3.0;    ///< one rod (m): the projection ahead and the steer's count
  double rejoin_m = 30.0;       ///< the steer back rejoins the plan this far ahead of the bit (m)
  SeparationOptions separation; ///< the utilities' SF and action levels
  /// A refit (the job run again on everything) once the stations or the fixes grew by this
  /// fraction since the last run (and by `refit_min_rows` rows or one fix); 0: every change.
  double refit_growth = 0.1;
  int refit_min_rows = 10;
  /// The refit runs in the background (false: by the refresh after the one that calls for it).
  bool refit_in_background = true;
  /// Throws ArgumentError for a length not finite or out of range (0…100 m; a rod and the
  /// rejoin distance > 0), a refit growth outside 0…10 or negative rows.
  void validate() const;
};

/// A point against the plan: where it lies, its offset from the plan's closest point (m, right
/// and high, looking along the plan) and the 95 % half-width of each (1.96 σ).
struct PlanOffset {
  Eigen::Vector3d position_N = Eigen::Vector3d::Zero();
  double md_m = 0.0, plan_md_m = 0.0;
  double right_m = 0.0, high_m = 0.0, band_right_m = 0.0, band_high_m = 0.0;
};

struct SteerPicture {
  double md_m = 0.0;  ///< the last station's
  bool has_plan = false;
  PlanOffset sensor, bit, ahead;  ///< the last station, the bit, one rod ahead of the bit
  double curvature_deg_per_30m = 0.0;  ///< the last course's
  /// The turn from the bit back onto the plan at `rejoin_m` ahead (with a plan).
  ConstantTurn steer;
  int rods = 0;
  struct Utility {
    std::string name;
    double least_sf = 0.0, md_m = 0.0, distance_m = 0.0;
    SeparationLevel level = SeparationLevel::Clear;
    std::string direction;
  };
  std::vector<Utility> utilities;
};

/// The steer picture of a job's result (its fused path, plan and utilities).
SteerPicture steer_picture(const JobResult& r, const LiveJobOptions& options);

class LiveJob {
 public:
  /// Over JOB.json at `job_file`; nothing is read until the first refresh.
  LiveJob(std::filesystem::path job_file, LiveJobOptions options);
  ~LiveJob();
  LiveJob(const LiveJob&) = delete;
  LiveJob& operator=(const LiveJob&) = delete;

  /// Takes in what changed since the last refresh; true when the state moved on (a new result
  /// or a new error). Throws only Interrupted (the job options' stop flag).
  bool refresh();

  const std::optional<JobResult>& result() const { return result_; }
  const std::optional<SteerPicture>& picture() const { return picture_; }
  /// The last input that could not be used ("stations.csv line 41, column 3: …"), empty when
  /// the last refresh succeeded; and when it was seen (s since 1970).
  const std::string& error() const { return error_; }
  double error_utc_s() const { return error_utc_s_; }
  std::uint64_t version() const { return version_; }  ///< counts the states
  double updated_utc_s() const { return updated_utc_s_; }  ///< when the result was made
  double compute_s() const { return compute_s_; }          ///< how long the last refresh took
  /// Whether the last state was taken on from the one before (extend_job) rather than a run of
  /// the job; whether a refit is running.
  bool extended() const { return extended_; }
  bool refitting() const;
  /// Waits for a refit running and takes it in (as refresh); false when none ran.
  bool settle();

 private:
  struct Snapshot;
  JobResult run_fully(const JobSpec& spec, JobSpec run);
  void finish(JobResult r, const JobSpec& spec, detail::LiveRunInputs inputs, const std::string& fingerprint,
              std::chrono::steady_clock::time_point started);
  void start_refit(const JobSpec& run);
  bool take_refit();
  std::filesystem::path job_file_;
  LiveJobOptions options_;
  std::unique_ptr<Snapshot> snapshot_;
  std::optional<JobResult> result_;
  std::optional<SteerPicture> picture_;
  std::string error_;
  double error_utc_s_ = 0.0, updated_utc_s_ = 0.0, compute_s_ = 0.0;
  std::uint64_t version_ = 0;
  bool extended_ = false;
};

}  // namespace hddcal
