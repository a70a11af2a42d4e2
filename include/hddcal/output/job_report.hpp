// A job's OUT_DIR (docs/job.md): every file by its name, written by the formats' own writers,
// and the job's page.
#pragma once

#include <filesystem>
#include <functional>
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

/// Every file a job may write into OUT_DIR, by name.
const std::vector<std::string>& job_file_names();

/// Refuses (InputError) an OUT_DIR whose files would be one of the job's inputs, before any work.
void check_job_out_dir(const JobSpec& job, const std::filesystem::path& dir);

/// Writes OUT_DIR (job_files) all or none, the one writer of the CLI and Python: created where
/// absent (and removed again on failure), the files of an earlier run this one does not write
/// (interference.json, report.html) removed, so that it holds only this run's files.
/// `proceed`: as write_files_atomic's.
void write_job_out_dir(const JobResult& result, const std::filesystem::path& dir, bool report,
                       const std::string& generated, const std::function<bool()>& proceed = {});

}  // namespace hddcal
