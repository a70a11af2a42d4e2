// Where the housing points, from the two fields it measures, and how much that scatters over
// a roll group: the accuracy metric of the CircuitPython_mag_cal project (tests/data/sap6/README.md),
// used by the survey's report and by the general model's cross-validation.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hddcal {

/// The housing's x axis in the navigation frame N (North of the field's horizontal part,
/// East, Down along gravity) from gravity and the Earth's field measured in H (any units):
/// [cos P cos A, cos P sin A, −sin P] for the surveyed pitch P and azimuth A.
Eigen::Vector3d pointing_in_nav(const Eigen::Vector3d& gravity_H, const Eigen::Vector3d& field_H);

/// The spread of the pointing vectors of one roll group: their sample standard deviation per
/// component (n − 1), the norm of those, as an angle (deg). 0 for fewer than two.
double pointing_spread_deg(const std::vector<Eigen::Vector3d>& pointing);

}  // namespace hddcal
