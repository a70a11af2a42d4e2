// The calibration report: one self-contained HTML page (no network, no files beside it) that
// shows what an engineer checks before trusting a calibration, in the manner of the paper's
// Figs. 3–8 and Table 1: each triad's components during the roll and azimuth turns, raw and
// corrected, with the model's expected curves; the residuals per step with the outliers
// marked; the angles with their uncertainties, offsets, fields, noise and flags; and, for
// tracking, the position error against range and the located coil positions; for a bore
// path, its plan view and vertical section with the 95 % ellipses of its stations.
//
// The plots are drawn by Chart.js (Debian's libjs-chart.js, MIT), compiled into the library
// and inlined into the page with the report's own script; the data travel as JSON inside it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"
#include "hddcal/navigation/borepath/path_locator.hpp"
#include "hddcal/navigation/borepath/separation.hpp"
#include "hddcal/navigation/borepath/well_arcs.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/navigation/survey/survey_pipeline.hpp"

namespace hddcal {

/// Tracking results to show.
struct ReportTracking {
  std::string title;  ///< e.g. "300 simulated epochs" or the tracking file's name
  /// One curve of error against range, e.g. "raw", "paper", "ml".
  struct Series {
    std::string name;
    std::vector<double> range_m, value_m;  ///< parallel
    /// The fixes' 1σ (m, √trace of the covariance), parallel, where known: drawn as the
    /// 2σ band the errors should stay within about 95 % of the time (for a 3-D error the
    /// norm's RMS is this σ).
    std::vector<double> sigma_m = {};
  };
  std::vector<Series> error_vs_range;
  /// What value_m is: the position error against the truth, or (without a truth) the shift
  /// the correction makes to the located position.
  std::string value_label = "position error (m)";
  std::vector<Eigen::Vector3d> positions_N;  ///< located coil positions (m, N), corrected
  std::vector<Eigen::Vector3d> truth_N;      ///< true positions (m, N), where known; else empty
  /// The fixes' covariances (m², N), parallel to positions_N, where known: their horizontal
  /// 95 % ellipses are drawn in the plan view.
  std::vector<Eigen::Matrix3d> covariance_N;
};

/// A bore path to show: plan view and vertical section with the 95 % ellipses.
struct ReportPath {
  std::string title;                          ///< e.g. the stations file's name and the model
  std::vector<double> md_m;                   ///< per station
  std::vector<Eigen::Vector3d> positions_N;   ///< minimum curvature (m, N: north, east, down)
  std::vector<Eigen::Matrix3d> covariance_N;  ///< per station (m²)
  std::vector<Eigen::Vector3d> plan_N;        ///< the designed path (m, N), where given
  /// Per station its deviation from the plan (where there is one), the survey's and the fused
  /// path's: the driller's left/right and up/down are read against the plan, else against the
  /// straight line entry–exit.
  std::vector<PlanDeviation> plan_deviation, fused_plan_deviation;
  /// With coil fixes: the path conditioned on them (m, N; m²) and the coils (their surveyed
  /// positions, used or left out).
  std::vector<Eigen::Vector3d> fused_N;
  std::vector<Eigen::Matrix3d> fused_covariance_N;
  struct Coil {
    double md_m = 0.0;
    Eigen::Vector3d position_N = Eigen::Vector3d::Zero();
    bool used = true;
    double normalised = 0.0;
  };
  std::vector<Coil> coils;
  /// Ellipses drawn at this many stations, evenly spaced, and at the last.
  std::size_t ellipses = 12;
};

/// A survey run corrected for the drill string's interference: per station |B| and the dip
/// against the reference before and after the correction, the estimate with its σ (which terms
/// the run determines and why not), the stations rejected.
struct ReportRun {
  std::string title;               ///< e.g. the stations file's name
  const SurveyRun* run = nullptr;  ///< with an interference estimate and reference checks
  std::vector<double> md_m;        ///< per station; empty: their index
};

/// Two bores meeting: both bores' last stations (fused) near the meeting, where the fixes put
/// B's coil from A, and B − A's 95 % ellipse about A's end.
struct ReportMeeting {
  std::vector<Eigen::Vector3d> a_N, b_N;           ///< each bore's stations over its last 60 m (m, N)
  Eigen::Vector3d a_end_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_minus_a = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> coil_N;             ///< per fix: A's point + the fix's vector
  std::vector<bool> used;
  double a_azimuth_rad = 0.0;                      ///< A's last azimuth: the section's
  /// The numbers beside the pictures: (label, value with its unit) rows, the meeting in the
  /// driller's words, and per fix its md on A and B (m), whether used, its normalised residual.
  std::vector<std::pair<std::string, std::string>> numbers;
  std::string words;
  struct Fix {
    double md_a_m = 0.0, md_b_m = 0.0, normalised = 0.0, offset_m = 0.0;
    bool used = true;
  };
  std::vector<Fix> fixes;
};

/// A calibration certificate (records export): the record's identity, and each misalignment
/// angle over the unit's calibrations with its 2σ band, this one marked.
struct ReportCertificate {
  std::string unit, date, procedure_sha256, method;
  std::int64_t record_id = 0;
  std::optional<double> temperature_c;
  std::vector<std::string> flags;
  struct History {
    std::string name, unit;                 ///< e.g. "mag1 pitch", "deg"
    std::vector<std::int64_t> record_id;    ///< per calibration of the unit, in the order stored
    std::vector<std::string> date;
    std::vector<double> value, sigma;       ///< parallel (sigma 0: not known)
  };
  std::vector<History> history;
};

/// Anti-collision (`separation --report`): the least SF of all and its level first; per offset
/// SF against the reference's md with the levels as bands, the travelling cylinder (each row's
/// clock position around the reference and its distance, coloured by level); plan and section
/// of the wells with both 95 % ellipses at the least SF of all.
struct ReportSeparation {
  std::string reference_name;
  double stop_below = 1.0, caution_below = 1.5;  ///< the action levels
  std::string depth_unit = "m";                  ///< the md's unit on the page
  double m_to_depth_unit = 1.0;                  ///< 1/0.3048 for ft
  struct Offset {
    std::string name;
    std::vector<SeparationRow> rows;
    WellArcs reference, offset;  ///< both wells as the rows were computed on
  };
  std::vector<Offset> offsets;
};

struct ReportInput {
  std::string title = "hddcal calibration report";
  std::string generated;  ///< a line on how the page was made (command, date)
  /// The calibration to show; may be null for a tracking-only page.
  const Calibration* calibration = nullptr;
  /// The procedure it came from: the turn plots and residuals need it; may be null.
  const Recording* recording = nullptr;
  /// The thermal chamber recording the calibration's thermal terms came from: each shot's
  /// magnitude before and after the compensation; may be null.
  const Recording* thermal_recording = nullptr;
  std::optional<ReportTracking> tracking;
  std::optional<ReportPath> path;
  std::optional<ReportRun> run;
  /// A second bore (two bores meeting) and the meeting itself.
  std::optional<ReportPath> path_b;
  std::optional<ReportMeeting> meeting;
  /// Anti-collision: the page leads with it.
  std::optional<ReportSeparation> separation;
  /// A certificate's identity and history (then the calibration's table follows).
  std::optional<ReportCertificate> certificate;
  /// The path first, before the calibration (a job's page: what the driller reads first).
  bool lead_with_path = false;
  /// A step is marked as an outlier when its whitened residual norm exceeds this (σ units).
  double outlier_sigma = kOutlierSigma;
};

/// The report page. Throws ArgumentError when the calibration does not belong to the
/// recording (other triads).
std::string report_html(const ReportInput& input);

}  // namespace hddcal
