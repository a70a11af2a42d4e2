// A crossing's job (JOB.json, `hddcal.job.v1`, docs/job.md): what a crew's instruments
// recorded and where, the input of `hddcal job`. Its reader and its writer.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/error_model.hpp"

namespace hddcal {

/// One surface coil of a job: the tracking log the unit recorded of it, and where it was.
struct JobCoil {
  std::filesystem::path log;  ///< its raw tracking log (docs/formats.md, "Tracking log")
  double md_m = 0.0;          ///< the unit's md while it recorded the log (m)
  /// The coil's surveyed position in the path frame: true north, east, TVD below the tie-on (m).
  Eigen::Vector3d position_N = Eigen::Vector3d::Zero();
  double position_sigma_m = 0.0;  ///< its 1σ per axis (m)
  /// Its moment while the current is positive, in true north, east, down (A·m²).
  Eigen::Vector3d moment_N = Eigen::Vector3d::Zero();
  /// Its square wave's frequency (Hz, key `coil_frequency_hz`); unset: the tracker's default.
  std::optional<double> frequency_hz;
};

/// The site of a job, for the reference field of the WMM2025 (instead of a REFERENCE.json).
struct JobSite {
  double latitude_deg = 0.0, longitude_deg = 0.0, height_m = 0.0;  ///< WGS84 geodetic (deg, m)
  std::string date;                                                 ///< YYYY-MM-DD
};

/// The site's own reference from reference shots (JOB.json `reference_shots`; docs/site-field.md):
/// the shots' file and the staked line's true azimuth with its σ.
struct JobReferenceShots {
  std::filesystem::path shots;
  double line_azimuth_deg = 0.0, line_azimuth_sigma_deg = 0.05;
};

/// The as-built the job writes (JOB.json `as_built`; docs/as-built.md): the path placed on a
/// projected CRS, in the formats asked.
struct JobAsBuilt {
  std::string crs;  ///< as PROJ names it: "EPSG:32633"
  /// The path frame's origin on the grid: easting, northing (the CRS's unit), elevation (m);
  /// unset: the job's site (latitude, longitude, height).
  std::optional<Eigen::Vector3d> entry;
  std::vector<std::string> formats{"csv", "geojson", "kml", "dxf", "landxml"};
};

/// A utility in the ground near the bore (JOB.json `utilities`; docs/steer.md): its as-built
/// line (AS_BUILT.csv, docs/anticollision.md) and the σ per axis of a line without σ columns.
struct JobUtility {
  std::string name;
  std::filesystem::path line;
  std::optional<double> sigma_m;
};

/// A job. Paths are absolute once read (JOB.json gives them relative to its folder); an empty
/// path is a file not given.
struct JobSpec {
  std::string source;  ///< the file it was read from (messages name it); empty for one built in code
  std::string name;
  std::filesystem::path procedure;    ///< the unit's calibration procedure (calibrated by the job)
  std::filesystem::path calibration;  ///< or a calibration already made (one of the two)
  std::filesystem::path thermal;      ///< optional: the unit's thermal recording
  std::optional<JobSite> site;        ///< the site and date (WMM2025) ...
  std::filesystem::path reference;    ///< ... or a REFERENCE.json (one of the two)
  /// Optional: reference shots, whose field, dip and declination replace the site's (its
  /// latitude, gravity and convergence kept).
  std::optional<JobReferenceShots> reference_shots;
  /// Optional: a base station's record of the field while the bore was drilled (IAGA-2002, one
  /// file a day): its variation removed from every station (their time_utc), counted from the
  /// reference shots' time (else the stations' median).
  std::vector<std::filesystem::path> base_station;
  /// Optional (JOB.json start_utc, ISO 8601): where the procedure, the shots or the stations
  /// carry time_s, the time in UTC they count from (s since 1970).
  std::optional<double> start_utc_s;
  std::filesystem::path bha;          ///< optional: the BHA's geometry (hddcal.bha.v1)
  std::string interference = "auto";  ///< auto, dual, msa or off (as survey --interference)
  std::filesystem::path stations;     ///< the unit's raw readings at every station (station, md_m, acc_*, magK_*)
  /// The entry: md, drilling inclination and true azimuth (rad), position in the path frame (m).
  TieOn tie_on;
  std::filesystem::path model;  ///< the ISCWSA tool model (OWSG CSV); empty: the unit's own
  std::filesystem::path plan;   ///< optional: the planned path
  std::optional<JobAsBuilt> as_built;  ///< optional: the as-built in the project's coordinates
  std::vector<JobUtility> utilities;   ///< optional: what the bore must keep clear of (steer)
  std::vector<JobCoil> coils;
  /// Throws ArgumentError for what a job cannot be: neither or both of procedure and calibration,
  /// of site and reference; an interference mode not known; no stations; a tie-on or a coil not
  /// finite, an md below 0, a σ below 0, a moment of zero or beyond 10⁶ A·m².
  void validate() const;
};

/// The job of JOB.json text; `folder` is the one relative paths start from. Throws InputError
/// naming `source` and the key (`coils[2].md_m: expected a number in 0…100000 m`).
JobSpec parse_job_spec(std::string_view text, const std::string& source, const std::filesystem::path& folder);
JobSpec read_job_spec(const std::filesystem::path& path);
/// The job as JOB.json, every path written relative to `folder` where it lies under it, numbers
/// at full precision.
std::string job_spec_to_json(const JobSpec& job, const std::filesystem::path& folder);

}  // namespace hddcal
