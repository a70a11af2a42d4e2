// A tracking run's files: the tracking result (formats.md, "Tracking result") and the report's
// tracking data (errors against a truth, or the correction's shift, against range).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hddcal/navigation/tracking/tracking_pipeline.hpp"
#include "hddcal/output/report.hpp"

namespace hddcal {

/// The tracking table's column names: the CSV's header and the keys of Python's track dict
/// take them from here. Python stacks the vector columns (north_m, east_m, down_m as
/// position_N; sigma_* as sigma_N; the covariance as covariance_N) and gives `reasons` as a list.
namespace tracking_column {
inline constexpr const char* kEpoch = "epoch";
inline constexpr const char* kRange = "range_m";
inline constexpr const char* kAzimuth = "azimuth_deg";  ///< the unit's, magnetic
inline constexpr const char* kPitch = "pitch_deg";
inline constexpr const char* kRoll = "roll_deg";
inline constexpr const char* kResidual = "residual_nT";
inline constexpr const char* kEllipseMajor = "ellipse_major_m";
inline constexpr const char* kEllipseMinor = "ellipse_minor_m";
inline constexpr const char* kEllipseAzimuth = "ellipse_azimuth_deg";
inline constexpr const char* kSnr = "snr";
inline constexpr const char* kQuality = "quality";
inline constexpr const char* kSamples = "samples";
inline constexpr const char* kFrequency = "coil_frequency_hz";
inline constexpr const char* kThermal = "thermal";
}  // namespace tracking_column

/// The tracking result: epoch, north_m, east_m, down_m, range_m, the unit's azimuth_deg,
/// pitch_deg, roll_deg, residual_nT, then sigma_north_m … ellipse_azimuth_deg, snr (empty
/// without input σ) and quality; a log's rows also samples and coil_frequency_hz.
std::string tracking_to_csv(const TrackRun& run);

/// The report's tracking data of `run`: positions (and covariances), and per epoch against
/// range the error against `truth_N` (where given: one per epoch) of the calibrated fixes and
/// of the raw ones (where the run has them, named "raw (no correction)"), or without a truth
/// the shift the correction makes. `calibrated_name` names the calibrated series.
ReportTracking tracking_report_data(const TrackRun& run, const std::vector<Eigen::Vector3d>& truth_N,
                                    const std::string& calibrated_name);

}  // namespace hddcal
