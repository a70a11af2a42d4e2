// Two bores meeting: MEETING.json (`hddcal.meeting.v1`, docs/intersect.md) and the ranging
// fixes' verdicts.
#pragma once

#include <string>
#include <vector>

#include "hddcal/core/path_fix.hpp"
#include "hddcal/navigation/borepath/intersect.hpp"

namespace hddcal {

/// MEETING.json: each bore's last station (fused), B − A fused and by the surveys alone with
/// their covariances, the vector in A's frame, the steer, the fixes used and those left out.
std::string meeting_to_json(const Intersection& intersection, const std::vector<RangingFix>& fixes);

/// Per ranging fix `md_a`, `md_b`, `used` (1 or 0), `normalised_residual`, `chi2_probability`
/// and its residual (north, east, down; m).
std::string ranging_verdicts_to_csv(const std::vector<RangingFix>& fixes, const Intersection& intersection);

}  // namespace hddcal
