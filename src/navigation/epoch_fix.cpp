#include "hddcal/navigation/epoch_fix.hpp"

#include <cmath>

namespace hddcal {

EpochFix locate_epoch(const std::vector<Triad>& triads, const DemodulatedEpoch& d, const Eigen::Vector3d& m,
                      const Calibration* cal, TrackingOptions o, bool synchronous, double moment_rel_sigma,
                      double mag_position_sigma_m) {
  o.coil_noise_nT = std::sqrt(d.coil_covariance.diagonal().mean());
  o.coil_covariance = d.coil_covariance;  // the fit weighted by the channels' full covariance
  EpochFix out;
  out.coil = d.coil;
  out.fix = locate_coil(triads, d.earth, d.coil, m, cal, o);
  if (!synchronous) {
    std::vector<Eigen::Vector3d> flipped;
    for (const auto& c : d.coil) flipped.push_back(-c);
    const CoilFix minus = locate_coil(triads, d.earth, flipped, m, cal, o);
    const bool ambiguous = std::abs(out.fix.chi2 - minus.chi2) < o.ambiguity_chi2;
    if (minus.chi2 < out.fix.chi2) out.fix = minus, out.coil = flipped;
    if (ambiguous) out.fix.ambiguous = true, out.fix.quality = FixQuality::Ambiguous;
  }
  FixInputSigma sigma;
  sigma.earth_noise = d.earth_sigma;
  sigma.coil_covariance = d.coil_covariance;
  sigma.moment_rel_sigma = moment_rel_sigma;
  sigma.mag_position_sigma_m = mag_position_sigma_m;
  out.uncertainty = fix_uncertainty(triads, d.earth, out.coil, m, cal, o, sigma, out.fix);
  return out;
}

}  // namespace hddcal
