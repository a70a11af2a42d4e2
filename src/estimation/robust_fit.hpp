// Private: what both ml models share around their solves: the noise σ per triad (start and
// re-estimate), the solver check, and the per-step diagnostics (weights, outliers named).
#pragma once

#include <ceres/ceres.h>

#include <optional>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal::detail {

/// The starting σ per triad (unit): the given σ, else 1 mg / 10 nT.
std::vector<double> initial_sigmas(const Recording& rec, const MlOptions& o);

/// Re-estimates the σ of every triad whose σ was not given from the whitened residual norms
/// ([step][triad]) of a fit with `sigma`: σ_k² = SSR_k / (3 n_k) · n / (n − p) over the steps
/// within kOutlierSigma, n residuals and p free parameters in all.
void reestimate_sigmas(std::vector<double>& sigma, const Recording& rec, const MlOptions& o,
                       const std::vector<std::vector<double>>& norms, std::size_t n_residuals, std::size_t n_parameters);

/// Throws SolverError ("the <what> failed: ...") when a solve failed.
void check_summary(const ceres::Solver::Summary& s, const char* what);

/// [step][triad]: true for a block rejected as a gross outlier.
using Rejected = std::vector<std::vector<bool>>;

/// A block this far out (|r|/σ) at the robust solution is a gross outlier (a bump, a step not
/// settled), not a tail of the noise or a model error: it is rejected in one more solve.
/// Between kOutlierSigma and this a step is flagged but keeps its Huber weight.
constexpr double kRejectSigma = 10.0;
/// Weight left to a rejected block: small but not 0, so that a step's own parameters stay
/// determined.
constexpr double kRejectedWeight = 1e-4;

/// The loss of one residual block: Huber with threshold `huber_sigma` (none when 0), scaled by
/// kRejectedWeight when rejected; nullptr for plain least squares.
ceres::LossFunction* block_loss(double huber_sigma, bool rejected);

/// The blocks beyond kRejectSigma; empty when there are none.
Rejected gross_outliers(const std::vector<std::vector<double>>& norms);

/// Fills cal.step_fits and the outlier_step flags from the whitened residual norms
/// ([step][triad]), the fitted angle of each step (deg, where the model has one) and the
/// Huber threshold (σ units; 0 = none).
void add_step_fits(Calibration& cal, const Recording& rec, const std::vector<std::vector<double>>& norms,
                   const std::vector<std::optional<double>>& angle_deg, double huber_sigma,
                   const Rejected& rejected = {});

/// Per triad Σ|r/σ|² over the steps whose norm is at most `exclude_sigma`, and their count.
std::vector<std::pair<double, int>> inlier_ssr(const std::vector<std::vector<double>>& norms, double exclude_sigma);

}  // namespace hddcal::detail
