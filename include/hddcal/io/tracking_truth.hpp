// The truth file of a simulated tracking recording (`*.tracking.truth.json`, `*.tracklog.truth.json`):
// its reader and its writer.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hddcal {

/// True coil positions of a simulated tracking recording (m, N), in epoch order: a JSON array
/// of objects with `north_m`, `east_m`, `down_m` (`*.tracking.truth.json`), or an object with
/// such an array under "epochs" (the tracking logs' `*.tracklog.truth.json`).
std::vector<Eigen::Vector3d> parse_tracking_truth(std::string_view text, const std::string& source);
std::vector<Eigen::Vector3d> read_tracking_truth(const std::filesystem::path& path);

/// One epoch of a tracking log's truth.
struct TrackingTruthEpoch {
  Eigen::Vector3d position_N = Eigen::Vector3d::Zero();  ///< the coil from the unit (m; north, east, down)
  Eigen::Vector3d pose_rad = Eigen::Vector3d::Zero();    ///< the unit's azimuth, pitch, roll (rad)
  Eigen::Vector3d moment_N = Eigen::Vector3d::Zero();    ///< the coil's moment, current positive (A·m², N)
};
/// The conditions a tracking log was recorded (simulated) in: its truth's "cfg".
struct TrackingTruthConditions {
  double moment_Am2 = 0.0;         ///< the coil's moment magnitude (A·m²)
  double rate_hz = 0.0;            ///< sample rate
  double window_s = 0.0;           ///< each epoch's window
  double coil_frequency_hz = 0.0;  ///< the square wave's
  bool synchronous = true;         ///< with a coil_state column
  double frequency_error = 0.0;    ///< relative, where asynchronous
  double mag_noise_nT = 0.0, acc_noise_mg = 0.0, mains_nT = 0.0;
  double drift_nT_per_min = 0.0;   ///< the Earth field's drift
  double settle_tau_s = 0.0;       ///< the coil current's settling time constant
};
/// The truth as `*.tracklog.truth.json`: {"epochs": [{epoch, distance_m, north_m, east_m,
/// down_m, azimuth_deg, pitch_deg, roll_deg, moment_N: [n, e, d]}], "cfg": {...}}, the layout
/// parse_tracking_truth reads, every number at full precision.
std::string tracking_truth_to_json(const std::vector<TrackingTruthEpoch>& epochs, const TrackingTruthConditions& conditions);

}  // namespace hddcal
