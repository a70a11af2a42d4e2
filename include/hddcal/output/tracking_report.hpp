// A tracking run's files: the tracking result (formats.md, "Tracking result") and the report's
// tracking data (errors against a truth, or the correction's shift, against range).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hddcal/navigation/tracking/tracking_pipeline.hpp"
#include "hddcal/output/report.hpp"

namespace hddcal {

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
