// The fix of a demodulated tracking-log epoch with its covariance: what `track` does per epoch
// of a raw log, for the command line and Python alike.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/navigation/tracking/demodulation.hpp"
#include "hddcal/navigation/tracking/fix_uncertainty.hpp"
#include "hddcal/navigation/tracking/tracking.hpp"

namespace hddcal {

struct EpochFix {
  CoilFix fix;
  FixUncertainty uncertainty;
  std::vector<Eigen::Vector3d> coil;  ///< the coil fields of the polarity kept (nT)
};

/// The fix alone (no covariance), as locate_epoch makes it; `coil`, where given, is set to the
/// coil fields of the polarity kept.
CoilFix fix_epoch(const std::vector<Triad>& triads, const DemodulatedEpoch& d, const Eigen::Vector3d& moment_N,
                  const Calibration* calibration, TrackingOptions options, bool synchronous,
                  std::vector<Eigen::Vector3d>* coil = nullptr);

/// Locates the coil of a demodulated epoch `d` (moment `moment_N`, A·m² in N): the dipole fit
/// weighted by the epoch's coil covariance. Without `synchronous` (no coil_state) the
/// polarity is unknown: both signs are fitted, the lower χ² kept, `ambiguous` where they
/// differ by less than options.ambiguity_chi2. Its covariance propagates the epoch's
/// Earth-field σ, the coil covariance, the calibration's covariance and the moment's and
/// positions' σ (`moment_rel_sigma`, `mag_position_sigma_m`).
EpochFix locate_epoch(const std::vector<Triad>& triads, const DemodulatedEpoch& d, const Eigen::Vector3d& moment_N,
                      const Calibration* calibration, TrackingOptions options, bool synchronous,
                      double moment_rel_sigma = 0.0, double mag_position_sigma_m = 0.0);

}  // namespace hddcal
