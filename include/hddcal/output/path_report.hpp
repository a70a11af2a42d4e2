// A bore path's files: PATH.csv and SOURCES.csv (formats.md), and the report's path data.
#pragma once

#include <string>
#include <vector>

#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/output/report.hpp"

namespace hddcal {

/// PATH.csv: per station md (as given), north_m, east_m, tvd_m, the covariance (nn_m2 … ev_m2),
/// the horizontal 95 % ellipse, inclination_deg, azimuth_true_deg; with a plan its deviation
/// from it (plan_md_m, high_m, right_m, along_m, their σ and the deviations in σ). With coil
/// fixes the positions, covariances and deviations are the fused ones, and the survey-only
/// position and ellipse follow (survey_north_m … survey_ellipse_azimuth_deg).
std::string path_to_csv(const std::vector<BoreStation>& stations, const BorePath& path);

/// The fixes' verdicts (formats.md, `path --fixes-out`): per fix md, the coil's position,
/// used (1) or left out (0), the normalised residual √(rᵀC⁻¹r) with its χ²(3) tail probability,
/// the residual (N, E, down; m) and its σ.
std::string fix_verdicts_to_csv(const std::vector<PathFix>& fixes, const FusedPath& fused);

/// SOURCES.csv: per station and error source the covariance (md,source,nn,ee,vv,ne,nv,ev;
/// m²), a TOTAL row per station. The path must carry the sources' covariances.
std::string path_sources_to_csv(const std::vector<BoreStation>& stations, const PathUncertainty& u);

/// The report's bore path: the stations with their covariance, the plan where there is one;
/// with coil fixes (those `path` was fused with) the fused path and the coils.
ReportPath report_path_data(const std::vector<BoreStation>& stations, const BorePath& path, const std::string& title,
                            const std::vector<PathFix>& fixes = {});

}  // namespace hddcal
