// A whole crossing's job of raw recordings with its truth (docs/job.md, "Simulated jobs"): a
// misaligned unit's calibration procedure; a crossing at a site whose local field lies within
// the WMM2025's σ of the model; the unit's raw readings at every station through its true
// misalignments and offsets with the BHA's interference; surface coils beside the bore with
// the raw tracking logs the unit recorded of them, still at their stations' poses; JOB.json.
// Like the other simulators it shares only the conventions with the estimators.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hddcal/io/job_spec.hpp"
#include "hddcal/simulation/bore_simulation.hpp"

namespace hddcal {

/// The most coils a simulated job has, and the most samples its coils' logs hold together.
inline constexpr double kMaxJobCoils = 1e4;
inline constexpr double kMaxJobLogSamples = 1e7;

/// The job's draws and conditions. Lengths in m, angles in deg, fields in nT.
struct JobSimSpec {
  std::uint64_t seed = 1;
  /// The unit: misalignments uniform within ±this (deg), offsets as simulation_preset's.
  double max_misalignment_deg = 3.0;
  /// The site and date; unset: drawn (latitude ±60°, any longitude, a date in 2026–2029).
  std::optional<JobSite> site;
  /// The crossing's true heading (deg, clockwise from true north); unset: drawn.
  std::optional<double> heading_true_deg;
  double length_m = 1000.0, depth_m = 15.0, entry_deg = 12.0, exit_deg = 10.0, radius_m = 300.0;
  double spacing_m = 9.6;  ///< station spacing (a drill-pipe joint)
  /// The BHA's poles: their count (0, 1: behind, 2: behind and ahead; −1: drawn 0–2), each
  /// giving a field uniform in [pole_min_nT, pole_max_nT] of random sign at its nearer
  /// magnetometer; a cross-axial field per magnetometer uniform in ±cross_axial_nT.
  int poles = -1;
  double pole_min_nT = 100.0, pole_max_nT = 800.0, cross_axial_nT = 30.0;
  /// The coils: at the stations nearest every coil_spacing_m of md, coil_right_m to the bore's
  /// right on the ground (the entry's level), surveyed to coil_sigma_m per axis, vertical with
  /// moment_Am2 (pointing up); each logged for coil_epochs epochs of coil_window_s at rate_hz.
  double coil_spacing_m = 150.0, coil_right_m = 3.0, coil_sigma_m = 0.02, moment_Am2 = 1500.0;
  int coil_epochs = 3;
  double coil_window_s = 4.0, rate_hz = 100.0;
  /// The tool in the hole and the depth (BoreSpec's: 0 none): the housing's sag (σ, × sin I,
  /// one draw per job) and tilt per station (deg); the md's stretch (relative) and error per
  /// station (m). The coils' md in JOB.json are the recorded ones.
  /// Reference shots of the unit near the entry (shots.csv, JOB.json reference_shots): 5 spots on
  /// a line of azimuth drawn in 0–360°, under the site's true (drawn) field.
  bool reference_shots = false;
  /// The field varies while the bore is drilled as this base station's record does (IAGA-2002
  /// files, copied into the job as base-N.min and named in JOB.json base_station): the shots at
  /// start_utc_s, then a station every station_interval_s. Empty: a constant field, no times.
  std::vector<std::filesystem::path> base_station_files;
  double start_utc_s = 1414936800.0;  ///< 2014-11-02T14:00:00Z (Boulder's active hour)
  double station_interval_s = 300.0;
  double tool_sag_deg = 0.0, tool_misalignment_deg = 0.0, md_stretch = 0.0, md_sigma_m = 0.0;
  /// Throws ArgumentError for a value out of range (the crossing's own checks, BoreSpec::validate),
  /// more than kMaxJobCoils coils or kMaxJobLogSamples samples in the coils' logs.
  void validate() const;
};

/// The truth of a simulated job.
struct JobTruth {
  std::vector<BoreTruthStation> stations;            ///< where the unit truly was (path frame)
  std::vector<Eigen::Vector3d> coil_N;               ///< each coil's true position (path frame, m)
  std::vector<Eigen::Vector3d> coil_unit_N;          ///< the unit's true position at each coil (m)
  double declination_deg = 0.0;                      ///< the site's true declination
  Eigen::Vector3d field_N_nT = Eigen::Vector3d::Zero();  ///< the true local field, magnetic N
  std::vector<double> poles_nT_m2;                   ///< the BHA's pole strengths (behind, ahead)
};

struct SimulatedJob {
  JobSpec job;  ///< its paths lie under the folder "/job" (the written job.json has them relative)
  /// Every file by its name in the job's folder, JOB.json ("job.json") first, the truth
  /// ("truth.json", `hddcal.job-truth.v1`) last.
  std::vector<std::pair<std::string, std::string>> files;
  JobTruth truth;
};

SimulatedJob simulate_job(const JobSimSpec& spec);

/// Writes the job's files into `folder` (created where missing), all or none.
void write_simulated_job(const SimulatedJob& job, const std::filesystem::path& folder);

}  // namespace hddcal
