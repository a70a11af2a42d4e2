// Reference shots (docs/site-field.md): the site's own total field, dip and declination,
// measured with the calibrated unit laid on a staked line of known true azimuth, at several
// spots, forward and back along the line, in the industry's in-field referencing.
//
// Per shot the survey's magnetic azimuth A_m, total field and dip; the declination is the
// line's true azimuth − A_m (+ 180° for a back shot). Per spot the mean of its forward shots'
// and of its back shots' (a housing askew on the line by δ reads A + δ forward and A + 180° − δ
// back: their mean cancels it). σ per spot: the shots' noise and the housing on the line
// (`housing_sigma_deg` per shot) over their number, the calibration's own part (common to every
// spot and shot, from its covariance) and the line's azimuth σ (common) added once to the
// site's value. A spot that disagrees with the others in field, dip or declination beyond a
// family-wise threshold (steel under it, a car parked beside it) is left out, the worst first,
// until the rest agree; fewer than two agreeing spots is a refusal.
#pragma once

#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/error_model.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/io/site_reference_json.hpp"

namespace hddcal {

struct ReferenceShotsOptions {
  double line_azimuth_deg = 0.0;         ///< the line's true azimuth, forward (deg, clockwise from north)
  double line_azimuth_sigma_deg = 0.05;  ///< its 1σ (deg): two stakes set out with GNSS
  double housing_sigma_deg = 0.1;        ///< the housing's own azimuth on the line, 1σ per shot (deg)
  /// The family-wise false-alarm rate of the spots' agreement: a spot is left out when its
  /// field, dip or declination lies beyond z σ of the others', z the Šidák threshold for
  /// 3 × spots tests at this rate (5 spots: 3.99σ).
  double family_alpha = 1e-3;
  /// Throws ArgumentError for an azimuth or σ out of range.
  void validate() const;
};

/// One spot's shots, reduced.
struct ReferenceSpot {
  std::string name;         ///< the `station` column's value
  int forward = 0, back = 0;  ///< its shots
  double field_nT = 0.0, dip_rad = 0.0, declination_rad = 0.0;  ///< its means
  double field_sigma_nT = 0.0, dip_sigma_rad = 0.0, declination_sigma_rad = 0.0;  ///< their σ (noise and housing)
  bool used = true;
  std::string reason;       ///< why it was left out
};

struct ReferenceShots {
  /// The site's reference from the spots used: field, dip, declination with their 1σ
  /// (calibration and line included); gravity the shots' mean.
  SiteReference reference;
  std::vector<ReferenceSpot> spots;
  int used = 0;
};

/// The reference of `shots` (a survey recording with columns `station` and `direction`,
/// forward/back; formats.md), corrected by `calibration`. Throws InputError naming the file
/// (no station or direction column, a direction other than forward/back, a spot without both
/// directions), InconsistentError when fewer than two spots agree.
ReferenceShots reference_from_shots(const SensorLog& shots, const Calibration& calibration,
                                    const ReferenceShotsOptions& options);

/// The shots' reference as REFERENCE.json (io/site_reference_json.hpp's keys, which every
/// --reference reads), with "Source": "reference shots", the line, every spot (its values, σ,
/// used or why not) and, where `model` is given (the WMM at the site and date), its values and
/// the differences in σ of both: beyond 4σ a "Warning" (a crustal anomaly, or a wrong line).
std::string reference_shots_to_json(const ReferenceShots& shots, const ReferenceShotsOptions& options,
                                    const ReferenceProvenance& provenance, const SiteReference* model);

}  // namespace hddcal
