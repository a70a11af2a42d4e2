// A job's OUT_DIR (docs/job.md): every file by its name, written by the formats' own writers,
// and the job's page.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hddcal/io/path_fixes.hpp"
#include "hddcal/job/job.hpp"

namespace hddcal {

/// Each fix's verdict in the job's fixes.csv, one per coil that gave a fix: used by the
/// path, or left out before the fusion (its quality) or by it (its normalised residual).
std::vector<FixVerdict> job_fix_verdicts(const JobResult& result);

/// The files of OUT_DIR by name: calibration.json, reference.json, survey.csv,
/// interference.json (where the run estimated it), fixes.csv (with each fix's verdict),
/// model.csv, path.csv, job.log; with `report` also report.html (`generated`: its line on how
/// it was made).
std::vector<std::pair<std::string, std::string>> job_files(const JobResult& result, bool report,
                                                           const std::string& generated = {});

}  // namespace hddcal
