// The horizontal 95 % ellipse of a position's covariance: what a guidance engineer steers by.
#pragma once

#include <Eigen/Core>

namespace hddcal {

/// χ² of 2 degrees of freedom at 95 %: the horizontal ellipse's scale.
inline constexpr double kChi2Horizontal95 = 5.991464547107979;

struct HorizontalEllipse {
  double major_m = 0.0, minor_m = 0.0;  ///< semi-axes at 95 % (m)
  double azimuth_deg = 0.0;             ///< of the major axis, clockwise from North, in [0, 180)
};

/// The 95 % ellipse of the north/east block of `covariance_N` (m², N = north, east, down).
HorizontalEllipse horizontal_ellipse_95(const Eigen::Matrix3d& covariance_N);

}  // namespace hddcal
