// PATH.csv's reader (docs/formats.md, "Bore path"): the path as `path`, `job` or `intersect`
// wrote it, read back as an offset for the separation. Columns md (the reference's depth units:
// `depth_to_m`), north_m, east_m, tvd_m, nn_m2, ee_m2, vv_m2, ne_m2, nv_m2, ev_m2,
// inclination_deg, azimuth_true_deg; the rest (ellipses, the survey-only path) ignored.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "hddcal/core/written_path.hpp"

namespace hddcal {

/// Reads a written path: two stations or more, md increasing, positions within 100 km, each
/// covariance symmetric and positive semi-definite (to its printed digits). InputError at the cell.
WrittenPath parse_path_csv(std::string_view text, const std::string& source, double depth_to_m = 1.0);
WrittenPath read_path_csv(const std::filesystem::path& path, double depth_to_m = 1.0);

}  // namespace hddcal
