// The interference estimate file (`hddcal.interference.v1`, written by `survey
// --interference-out`): what a tool model takes from it.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hddcal {

/// What the run's estimate leaves of the axial interference.
struct InterferenceSummary {
  std::string mode;             ///< auto, dual, msa
  double mean_axial_sigma_nT;   ///< 1σ of the magnetometers' mean axial field (nT)
  bool determined = true;       ///< every magnetometer's axial field determined by the run
  /// Per magnetometer its correction ΔB_H (nT, housing frame: `field_H_nT`), what the survey
  /// subtracted from its calibrated readings; empty where the file has none.
  std::vector<std::pair<std::string, Eigen::Vector3d>> field_H_nT;
};

/// Reads the summary: σ² = r Σ_θ rᵀ with r the mean over the magnetometers of their field
/// maps' axial rows. Throws InputError (source, what is wrong) for another format, a missing
/// key, a covariance not square of θ's size or a σ not finite.
InterferenceSummary parse_interference_summary(std::string_view text, const std::string& source);
InterferenceSummary read_interference_summary(const std::filesystem::path& path);

}  // namespace hddcal
