// The crossing as one job (docs/job.md): from what a crew's instruments recorded to the fused
// path. One call that `hddcal job` and Python's `job()` share:
//
//   1. the unit's calibration, from its procedure (and thermal recording) or as given;
//   2. the site's reference field (the WMM2025 at the site and date, with its σ), or as given;
//   3. every station surveyed with the calibration and the run's interference estimate, its
//      corrected magnetic azimuth turned to true north by the declination;
//   4. each coil's tracking log located with the same calibration and interference correction,
//      checked against its station (the unit stood there: the same inclination and azimuth),
//      the relative position turned to true north: one fix per coil; a coil with no good epoch
//      is kept with its reasons and left out;
//   5. the path from the tie-on with the tool model (the job's own: the unit's calibration, the
//      run's interference, the reference's declination σ in ISCWSA Rev5's terms), conditioned
//      on the fixes; a fix that disagrees with the rest beyond its σ left out.
#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/bha.hpp"
#include "hddcal/core/calibration.hpp"
#include "hddcal/core/error_model.hpp"
#include "hddcal/core/path_fix.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/io/job_spec.hpp"
#include "hddcal/io/plausibility.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/navigation/borepath/tool_model.hpp"
#include "hddcal/navigation/survey/survey_pipeline.hpp"
#include "hddcal/navigation/tracking/tracking_pipeline.hpp"

namespace hddcal {

struct JobOptions {
  CalibrationOptions calibration;  ///< how a procedure is calibrated (default: maximum likelihood)
  FusionOptions fusion;            ///< the fixes' outlier test
  /// The limits of every reader, and the stop flag polled by every step (ReadOptions::stop):
  /// Interrupted when it turns true.
  ReadOptions read;
  /// Where a coil's log and its station disagree: the unit is still at its station while it
  /// logs the coil, so its inclination and azimuth must agree with the station's within this
  /// (deg) and 5σ of their difference, whichever is larger.
  double station_match_deg = 3.0;
  /// The unit's own tool model for an HDD bore (ToolModelOptions): the md's random error per
  /// station (m; ISCWSA's 0.35 m is an offshore rig's depth reference) and the housing's tilt in
  /// the hole from station to station (deg, random, high side and lateral).
  double md_sigma_m = 0.02;
  double tool_tilt_deg = 0.075;
  /// Throws ArgumentError for an option out of range.
  void validate() const;
};

/// One coil of the job: its run, its fix, its verdict before the fusion.
struct JobCoilOutcome {
  TrackRun run;
  /// The coil's fix (true north, the path frame): the mean of its ok epochs, or of all where none is.
  std::optional<PathFix> fix;
  /// Why the fix is left out of the path before the fusion (no ok epoch: the first epoch's
  /// reasons); empty when it is fused.
  std::string left_out;
  /// The fix's place among JobResult::fixes (the fusion's input), where it has one.
  std::optional<std::size_t> fusion_index;
};

struct JobResult {
  JobSpec job;
  Calibration calibration;
  std::optional<Recording> procedure;  ///< where the job calibrated the unit
  SiteReference reference;
  ReferenceProvenance provenance;
  /// The epoch the site's reference holds at (s since 1970): the reference shots' median time,
  /// where they carry times; what a base station's variation is counted from.
  std::optional<double> reference_epoch_utc_s;
  /// The largest change of the field a base station's record removed from the stations (nT).
  std::optional<double> base_station_range_nT;
  /// The declination's random error per station the base station leaves (rad): the tool
  /// model's DECR (docs/site-field.md).
  std::optional<double> base_station_random_declination_rad;
  /// The epoch the base station's variation is counted from (s since 1970).
  std::optional<double> base_station_epoch_utc_s;
  std::optional<BhaGeometry> bha;      ///< the BHA's geometry, where the job gives one      ///< its model, date and site (empty for a given reference)
  SensorLog stations_log;
  SurveyRun survey;
  /// md, drilling inclination, true azimuth of every station that passes its checks (the
  /// path's); those that fail are left out, with a line in `log`.
  std::vector<BoreStation> stations;
  std::vector<std::size_t> station_rows;  ///< per station its row of the survey (survey.stations)
  std::vector<double> row_md_m;           ///< every row's md (m), parallel to survey.stations
  std::vector<JobCoilOutcome> coils;   ///< in the job's order
  std::vector<PathFix> fixes;          ///< the fusion's fixes: the coils' not left out, in the job's order
  ErrorModel model;                    ///< the tool model used
  std::vector<ToolModelTerm> model_terms;  ///< what the job's own model set from what it measured
  std::vector<BoreStation> plan;
  BorePath path;
  /// What each step did and measured, a line each (the CLI's terminal and job.log).
  std::vector<std::string> log;
};

/// Runs the job. Every file is read once. Throws InputError naming the file and what is wrong
/// (a calibration of another unit's triads, a coil log whose Earth field or orientation does not
/// match its station, a fix kilometres from the path); InconsistentError (the fusion refusing
/// fixes that mostly disagree), ObservabilityError, SolverError; Interrupted on stop.
JobResult run_job(const JobSpec& job, const JobOptions& options = {});

/// The job `base` (run_job's) taken on to `job`: `base.job` with rows appended to its stations
/// recording and coils appended to its list, nothing else changed (the caller knows the files:
/// job/live_job.hpp). What the base measured is held: the calibration, the site's reference,
/// the interference estimate (the new rows surveyed with it, the base station's variation
/// counted from the same epoch), the tool model with its terms sized by the fixes, the plan.
/// Only the new rows are surveyed and the new coils located; the path is conditioned on every
/// fix (one pass of the conditioning engine, linear in the stations and fixes). Unset where the
/// recording is not the base's grown (fewer rows, other columns) or the coils fewer. Throws as
/// run_job for what is new: a malformed row, a coil that does not fit its station, a fix
/// kilometres off, the fixes mostly disagreeing.
std::optional<JobResult> extend_job(const JobResult& base, const JobSpec& job, const JobOptions& options = {});

}  // namespace hddcal
