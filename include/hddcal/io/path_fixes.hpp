// FIXES.csv (docs/model.md, "One trajectory from surveys and coil fixes"): the coils located along a bore, one row per fix;
// and RANGING.csv (docs/intersect.md): one bore's unit locating the other bore's coil. Their readers and writers.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/path_fix.hpp"
#include "hddcal/io/bore_stations_csv.hpp"

namespace hddcal {

/// Reads the fixes: `md` (the stations' depth units: `units`), `coil_north_m`, `coil_east_m`,
/// `coil_tvd_m`, optional `coil_sigma_m` (default 0), `rel_north_m`, `rel_east_m`,
/// `rel_down_m`, `sigma_north_m`, `sigma_east_m`, `sigma_down_m`, `cov_ne_m2`, `cov_nd_m2`,
/// `cov_ed_m2`. Every number finite; positions within 100 km, the σ positive and below 1 km,
/// the covariance positive definite; at least one row; files up to 16 MiB. Throws InputError
/// at the cell (the whole row for a covariance not positive definite).
std::vector<PathFix> parse_path_fixes(std::string_view text, const std::string& source, const StationUnits& units);
std::vector<PathFix> read_path_fixes(const std::filesystem::path& path, const StationUnits& units);

/// FIXES.csv of `fixes`, the columns parse_path_fixes reads (md as written where a fix has its
/// text, else in m; coil_sigma_m always): positions to the µm, σ and covariances as the
/// shortest text that reads back as the same double, so that what is read back is the same
/// fix and its covariance stays positive definite however small.
std::string path_fixes_to_csv(const std::vector<PathFix>& fixes);

/// What became of a fix (a job's fixes.csv): whether the path used it, its normalised residual
/// (the fusion's leave-one-out Mahalanobis norm; NaN where it was not fused) and why it was
/// left out ("" where it was used).
struct FixVerdict {
  bool used = false;
  double normalised_residual = 0.0;
  std::string reason;
};
/// FIXES.csv as above with three more columns, `used` (1 or 0), `normalised_residual` and
/// `reason`, one verdict per fix (the reader ignores them). Throws ArgumentError for another count.
std::string path_fixes_to_csv(const std::vector<PathFix>& fixes, const std::vector<FixVerdict>& verdicts);

/// RANGING.csv (docs/intersect.md): A's md as `md_a_m` (m), `md_a_ft` (ft) or `md_a` (A's
/// stations' depth units: `units_a`), B's likewise (`md_b_m`, `md_b_ft`, `md_b` in `units_b`),
/// then the relative vector and its covariance as FIXES.csv has them, with the same checks, and
/// optionally `attitude`: `station` (the default) or `epoch` (RangingFix::Attitude). A row
/// repeating another (the same md and vector) is refused. Throws InputError at the cell.
std::vector<RangingFix> parse_ranging_fixes(std::string_view text, const std::string& source, const StationUnits& units_a,
                                            const StationUnits& units_b);
std::vector<RangingFix> read_ranging_fixes(const std::filesystem::path& path, const StationUnits& units_a,
                                           const StationUnits& units_b);
/// RANGING.csv of `fixes`: `md_a_m`, `md_b_m` (m, whatever the stations' units), the rest as
/// FIXES.csv's numbers, then `attitude`.
std::string ranging_fixes_to_csv(const std::vector<RangingFix>& fixes);

}  // namespace hddcal
