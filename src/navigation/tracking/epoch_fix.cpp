#include "hddcal/navigation/tracking/epoch_fix.hpp"

#include <cmath>
#include <utility>

namespace hddcal {

namespace {

/// The epoch's fit options: weighted by its coil covariance.
TrackingOptions weighted(TrackingOptions o, const DemodulatedEpoch& d) {
  o.coil_noise_nT = std::sqrt(d.coil_covariance.diagonal().mean());
  o.coil_covariance = d.coil_covariance;
  return o;
}

}  // namespace

CoilFix fix_epoch(const std::vector<Triad>& triads, const DemodulatedEpoch& d, const Eigen::Vector3d& m,
                  const Calibration* cal, TrackingOptions options, bool synchronous, std::vector<Eigen::Vector3d>* coil) {
  const TrackingOptions o = weighted(std::move(options), d);
  if (coil) *coil = d.coil;
  CoilFix fix = locate_coil(triads, d.earth, d.coil, m, cal, o);
  if (synchronous) return fix;
  std::vector<Eigen::Vector3d> flipped;
  for (const auto& c : d.coil) flipped.push_back(-c);
  const CoilFix minus = locate_coil(triads, d.earth, flipped, m, cal, o);
  const bool ambiguous = std::abs(fix.chi2 - minus.chi2) < o.ambiguity_chi2;
  if (minus.chi2 < fix.chi2) {
    fix = minus;
    if (coil) *coil = flipped;
  }
  if (ambiguous) fix.ambiguous = true, fix.quality = FixQuality::Ambiguous;
  return fix;
}

EpochFix locate_epoch(const std::vector<Triad>& triads, const DemodulatedEpoch& d, const Eigen::Vector3d& m,
                      const Calibration* cal, TrackingOptions o, bool synchronous, double moment_rel_sigma,
                      double mag_position_sigma_m) {
  EpochFix out;
  out.fix = fix_epoch(triads, d, m, cal, o, synchronous, &out.coil);
  o = weighted(std::move(o), d);
  FixInputSigma sigma;
  sigma.earth_noise = d.earth_sigma;
  sigma.earth_covariance = d.earth_covariance;
  sigma.coil_covariance = d.coil_covariance;
  sigma.moment_rel_sigma = moment_rel_sigma;
  sigma.mag_position_sigma_m = mag_position_sigma_m;
  out.uncertainty = fix_uncertainty(triads, d.earth, out.coil, m, cal, o, sigma, out.fix);
  return out;
}

}  // namespace hddcal
