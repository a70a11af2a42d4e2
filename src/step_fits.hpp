// Private: the per-step diagnostics both ml models report (weights, outliers named).
#pragma once

#include <optional>
#include <vector>

#include "hddcal/calibration.hpp"
#include "hddcal/recording.hpp"

namespace hddcal::detail {

/// Fills cal.step_fits and the outlier_step flags from the whitened residual norms
/// ([step][triad]), the fitted angle of each step (deg, where the model has one) and the
/// Huber threshold (σ units; 0 = none).
void add_step_fits(Calibration& cal, const Recording& rec, const std::vector<std::vector<double>>& norms,
                   const std::vector<std::optional<double>>& angle_deg, double huber_sigma);

/// Per triad Σ|r/σ|² over the steps whose norm is at most `exclude_sigma`, and their count.
std::vector<std::pair<double, int>> inlier_ssr(const std::vector<std::vector<double>>& norms, double exclude_sigma);

}  // namespace hddcal::detail
