// Private: the closed-form start of the general model. Per triad the scalar fit (an ellipsoid,
// or a sphere where the shots do not span one), then each shot's orientation from gravity and
// the first magnetometer's field by the TRIAD construction, then what the procedure shares
// between shots (a pointing per roll group, the azimuth turn's start), all from the readings.
#pragma once

#include <string>
#include <vector>

#include "estimation/general_model.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal::detail {

struct GeneralStart {
  GeneralParameters parameters;
  /// The triads whose shots do not span an ellipsoid: their scalar fit started from a sphere.
  std::vector<std::string> sphere_starts;
};

/// The start for `rec`: `group_of_step` as for GeneralProblem, `groups` the number of roll
/// groups, `scalar` whether K is estimated, `gravity_mg` the gravity that then fixes the
/// accelerometer's scale.
GeneralStart general_start(const Recording& rec, const std::vector<int>& group_of_step, std::size_t groups,
                           bool scalar, double gravity_mg);

}  // namespace hddcal::detail
