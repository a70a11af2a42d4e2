// A bore path's files: PATH.csv and SOURCES.csv (formats.md), and the report's path data.
#pragma once

#include <string>
#include <vector>

#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/output/report.hpp"

namespace hddcal {

/// PATH.csv: per station md (as given), north_m, east_m, tvd_m, the covariance (nn_m2 … ev_m2),
/// the horizontal 95 % ellipse, inclination_deg, azimuth_true_deg; with a plan its deviation
/// from it (plan_md_m, high_m, right_m, along_m, their σ and the deviations in σ).
std::string path_to_csv(const std::vector<BoreStation>& stations, const BorePath& path);

/// SOURCES.csv: per station and error source the covariance (md,source,nn,ee,vv,ne,nv,ev;
/// m²), a TOTAL row per station. The path must carry the sources' covariances.
std::string path_sources_to_csv(const std::vector<BoreStation>& stations, const PathUncertainty& u);

/// The report's bore path: the stations with their covariance, the plan where there is one.
ReportPath report_path_data(const std::vector<BoreStation>& stations, const BorePath& path, const std::string& title);

}  // namespace hddcal
