// The tracking pipeline: every epoch of a tracking recording (half-sums and half-differences)
// or of a raw tracking log (samples demodulated per epoch) located, with its covariance, its
// Earth-field QC against a reference and its quality. One call for what `hddcal track`,
// `demo` and Python's `track()` / `track_log()` report.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/path_fix.hpp"
#include "hddcal/io/plausibility.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/navigation/tracking/demodulation.hpp"
#include "hddcal/navigation/tracking/fix_uncertainty.hpp"
#include "hddcal/navigation/survey/survey.hpp"
#include "hddcal/navigation/tracking/tracking.hpp"

namespace hddcal {

struct TrackRunOptions {
  /// The dipole fit (magnetometer positions, coil noise, first guess): one position per
  /// magnetometer of the input is needed.
  TrackingOptions tracking;
  /// The coil's moment (A·m², N) of every epoch; unset: each row's coil_m_n/e/d columns.
  std::optional<Eigen::Vector3d> coil_moment_N;
  /// The Earth-field QC of each epoch: its total field and dip against these references
  /// (SurveyOptions' limits); an epoch without references passes.
  SurveyOptions earth_reference;
  /// The Earth-field noise per reading (mg, nT) for the fixes' σ; 0 = the calibration's
  /// estimate. A recording without either has no σ; a log estimates its own per epoch.
  double acc_sigma_mg = 0.0, mag_sigma_nT = 0.0;
  double moment_rel_sigma = 0.0;      ///< relative σ of the coil moment (0.01 = 1 %)
  double mag_position_sigma_m = 0.0;  ///< σ per component of the magnetometer positions (m)
  /// Raw logs: the demodulation, and windows of this length (s) where the log has no epoch
  /// column (0: the log's own epochs).
  DemodulationOptions demodulation;
  double window_s = 0.0;
  /// Also locate every epoch without the calibration (the report's "raw").
  bool raw_fixes = false;
  /// The run's interference correction by magnetometer name (nT, H; a survey's estimate,
  /// InterferenceSummary::field_H_nT), set as tracking.interference_H in the input's triads'
  /// order once they are known; empty: none. A magnetometer it lacks: ArgumentError.
  std::vector<std::pair<std::string, Eigen::Vector3d>> interference_H;
  /// The magnetometers' positions by name (m, H; a BHA's), set as tracking.mag_positions_H in
  /// the input's magnetometers' order once they are known, so that a log listing mag2 before
  /// mag1 gets each its own; empty: tracking.mag_positions_H as given. A magnetometer it lacks:
  /// ArgumentError.
  std::vector<std::pair<std::string, Eigen::Vector3d>> mag_positions_by_name;
  /// Throws ArgumentError for an option out of range (the tracking's, a moment not within
  /// (0, 10⁶] A·m², a σ < 0, a reference the checks refuse).
  void validate() const;
};

struct TrackedEpoch {
  std::string epoch;                         ///< its identifier (the epoch column, else its index)
  std::size_t line = 0;                      ///< its (first) line in the input
  CoilFix fix;
  std::optional<FixUncertainty> uncertainty; ///< where the input σ are known
  FixAssessment quality;                     ///< its reasons not to be trusted, with their values
  std::optional<CoilFix> raw;                ///< without the calibration (TrackRunOptions::raw_fixes)
  std::size_t samples = 0;                   ///< logs: the samples the demodulation kept
  double frequency_hz = 0.0;                 ///< logs: the coil frequency used
  /// How the epoch's temperature was used (None: the calibration has no thermal terms).
  ThermalStatus thermal = ThermalStatus::None;
  /// The unit's md while it recorded the epoch (m), where the input gives it (an `md_m` column).
  std::optional<double> md_m;
};

struct TrackRun {
  std::string source;
  std::vector<Triad> triads;
  bool from_log = false;  ///< a raw tracking log (samples, frequency per epoch)
  std::vector<TrackedEpoch> epochs;
};

/// What turns a run at one station into a fix for a bore path (FIXES.csv, path fusion).
struct StationFixOptions {
  /// The unit's md while the coil was located (m); nullopt: each epoch's own (TrackedEpoch::md_m).
  std::optional<double> md_m;
  Eigen::Vector3d coil_N = Eigen::Vector3d::Zero();  ///< the coil's surveyed position: true N, E, TVD (m)
  double coil_sigma_m = 0.0;                         ///< its 1σ per axis (m; 0: exact)
  double declination_rad = 0.0;                      ///< true = magnetic + declination (rad)
  /// Keep a station none of whose epochs is ok, as the mean of all its epochs with its reason
  /// (StationFixes::reasons): a fix written for the record and left out of a path.
  bool keep_poor = false;
  /// Throws ArgumentError for a value not finite, an md or σ below 0.
  void validate() const;
};

/// The run's fixes for a bore path, one per station (md) the unit located the coil from.
struct StationFixes {
  std::vector<PathFix> fixes;          ///< in the order of the stations' first epochs
  std::vector<std::string> left_out;   ///< a station none of whose epochs is ok, with the first reason
  /// Per fix "" where it is the mean of ok epochs; with keep_poor, for a station without one, the
  /// first epoch's reasons.
  std::vector<std::string> reasons;
};

/// The run's fixes for a bore path: its epochs grouped by md (the options' md for every epoch,
/// else each epoch's own), and per md the epochs whose quality is ok (FixAssessment::ok), their
/// mean position relative to the unit turned from magnetic to true north by the declination,
/// with the mean of their covariances, turned likewise. The epochs of one station share its
/// orientation and the calibration, whose errors dominate a fix at 10–40 m and do not average
/// out: the mean covariance, not the mean's, is the fix's (a conservative σ where the noise
/// would average). A station with no ok epoch is left out (StationFixes::left_out; with
/// keep_poor it is kept, the mean of all its epochs, with its reasons). Throws
/// InconsistentError when no station is ok (without keep_poor), when the run has no σ, when some epochs carry an md
/// and others none, or when the options' md and the epochs' differ; ArgumentError when neither
/// gives an md.
StationFixes station_fixes(const TrackRun& run, const StationFixOptions& options);

/// Tracks every row of a tracking recording (acc, magK, coilK columns). Throws ArgumentError
/// for options the recording cannot serve (fewer magnetometer positions than magnetometers, a
/// calibration of other triads) and InputError (the row) for an epoch without a coil moment.
TrackRun track_recording(const SensorLog& log, const Calibration* calibration, const TrackRunOptions& options);

/// Tracks every epoch of a raw tracking log, one epoch's samples in memory at a time; `read`
/// gives the reader's limits and stop flag.
TrackRun track_log(const std::filesystem::path& path, const Calibration* calibration, const TrackRunOptions& options,
                   const ReadOptions& read = {});

/// Per epoch |position − truth| (m). Throws ArgumentError when the counts differ.
std::vector<double> fix_errors(const TrackRun& run, const std::vector<Eigen::Vector3d>& truth_N);

}  // namespace hddcal
