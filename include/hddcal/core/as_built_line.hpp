// A line already in the ground as surveyed (docs/anticollision.md, "Offsets of every kind"): a
// pipeline, a cable duct, found from the surface or with a locator, as N/E/TVD points joined by
// straight segments, each point with its 1σ per axis.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hddcal {

struct AsBuiltLine {
  std::string name;                         ///< for the rows and the terminal
  std::vector<Eigen::Vector3d> points_N;    ///< north, east, TVD (m) in the path frame, in order along the line
  std::vector<Eigen::Vector3d> sigma_N;     ///< each point's 1σ per axis (m)
};

}  // namespace hddcal
