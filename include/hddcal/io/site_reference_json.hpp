// The site's reference data (REFERENCE.json: gravity, the Earth's field and its declination,
// with their 1σ): its reader and its writer.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "hddcal/core/error_model.hpp"

namespace hddcal {

/// The site's reference data (`*.reference.json`: an object, or one under "reference"):
/// "G (m/s2)", "Btotal (nT)", "Dip (deg)", "Declination (deg)" required; "Latitude (deg)",
/// "Convergence (deg)", "Azimuth Ref" (TRUE or GRID), "Depth Units" (m or ft),
/// "Vertical Inc Limit (deg)", "Feet to metres conversion" optional.
/// Also the model's 1σ where given ("Btotal sigma (nT)", "Dip sigma (deg)", "Declination sigma
/// (deg)": `hddcal reference` writes them).
SiteReference parse_site_reference(std::string_view text, const std::string& source);
SiteReference read_site_reference(const std::filesystem::path& path);

/// Where a reference came from: the model, the site and the date (`hddcal reference`).
struct ReferenceProvenance {
  std::string model;        ///< "WMM-2025"
  std::string date;         ///< YYYY-MM-DD
  double decimal_year = 0.0;
  double longitude_deg = 0.0, height_m = 0.0;
};
/// The reference as REFERENCE.json (the layout parse_site_reference reads, the ISCWSA example's keys),
/// with its 1σ and the provenance.
std::string site_reference_to_json(const SiteReference& reference, const ReferenceProvenance& provenance);

}  // namespace hddcal
