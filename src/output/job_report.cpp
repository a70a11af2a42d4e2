#include "hddcal/output/job_report.hpp"

#include "hddcal/output/steer_page.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "hddcal/io/atomic_output.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/navigation/borepath/projected_path.hpp"
#include "hddcal/output/as_built_export.hpp"
#include "hddcal/output/path_report.hpp"
#include "hddcal/output/report.hpp"
#include "hddcal/output/survey_report.hpp"

namespace hddcal {

std::vector<FixVerdict> job_fix_verdicts(const JobResult& r) {
  std::vector<FixVerdict> out;
  for (const auto& c : r.coils) {
    if (!c.fix) continue;
    FixVerdict v;
    v.normalised_residual = std::numeric_limits<double>::quiet_NaN();
    if (!c.fusion_index) {
      v.reason = c.left_out;
    } else if (r.path.fused) {
      const FixResult& f = r.path.fused->fixes.at(*c.fusion_index);
      v.used = f.used;
      v.normalised_residual = f.normalised;
      if (!f.used)
        v.reason = fmt::format("disagrees with the path and the other fixes: {:.2f} m off, normalised residual {:.1f}",
                               f.residual_N.norm(), f.normalised);
    }
    out.push_back(std::move(v));
  }
  return out;
}

namespace {

/// The as-built (JOB.json as_built): the job's path placed on the project's grid, from its entry
/// or the site; as-built.<ext> per format. A placement PROJ cannot make is refused at the key.
std::vector<std::pair<std::string, std::string>> as_built_files(const JobResult& r) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!r.job.as_built) return out;
  const JobAsBuilt& a = *r.job.as_built;
  ProjectionOptions o;
  o.crs = a.crs;
  if (a.entry) o.entry_grid = *a.entry;
  else o.entry_geographic = Eigen::Vector3d(r.job.site->latitude_deg, r.job.site->longitude_deg, r.job.site->height_m);
  const WrittenPath path{r.stations, r.path.position_N(), r.path.covariance_N()};
  ProjectedPath placed;
  try {
    placed = place_path(path, o);
  } catch (const ArgumentError& e) {
    throw InputError(r.job.source, 0, 0, std::string("as_built: ") + e.what());
  }
  const std::string title = r.job.name.empty() ? r.job.stations.filename().string() : r.job.name;
  for (const std::string& f : a.formats) {
    const AsBuiltFormat format = as_built_format(f);
    out.emplace_back(std::string("as-built") + as_built_extension(format), as_built_text(placed, format, title));
  }
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> job_files(const JobResult& r, bool report, const std::string& generated) {
  // fixes.csv holds the fusion's input, so that `path --fixes` on it reproduces the fusion; a
  // coil left out before it (no ok epoch, logged outside the survey) is in job.log.
  std::vector<PathFix> fused;
  std::vector<FixVerdict> verdicts;
  const std::vector<FixVerdict> all = job_fix_verdicts(r);
  for (std::size_t c = 0, k = 0; c < r.coils.size(); ++c) {
    if (!r.coils[c].fix) continue;
    if (r.coils[c].fusion_index) fused.push_back(*r.coils[c].fix), verdicts.push_back(all[k]);
    ++k;
  }
  std::vector<std::pair<std::string, std::string>> files{
      {"calibration.json", calibration_to_json(r.calibration, r.procedure ? &*r.procedure : nullptr)},
      {"reference.json", site_reference_to_json(r.reference, r.provenance)},
      {"survey.csv", survey_to_csv(r.stations_log, r.survey)},
  };
  if (!r.survey.interference.empty()) files.emplace_back("interference.json", interference_to_json(r.survey.interference));
  files.emplace_back("fixes.csv", path_fixes_to_csv(fused, verdicts));
  files.emplace_back("model.csv", error_model_to_csv(r.model));
  files.emplace_back("path.csv", path_to_csv(r.stations, r.path));
  for (auto& f : as_built_files(r)) files.push_back(std::move(f));
  if (report) {
    ReportInput in;
    in.title = "hddcal job: " + (r.job.name.empty() ? r.job.stations.filename().string() : r.job.name);
    in.generated = generated;
    in.calibration = &r.calibration;
    in.recording = r.procedure ? &*r.procedure : nullptr;
    ReportRun run{r.job.stations.filename().string(), &r.survey, {}};
    run.md_m = r.row_md_m;
    in.run = run;
    in.lead_with_path = true;
    in.path = report_path_data(r.stations, r.path, r.model.info.name.empty() ? "the job's path" : r.model.info.name, r.fixes);
    files.emplace_back("report.html", report_html(in));
    // The driller's screen as of the job's end: the steer page with its state embedded.
    files.emplace_back("steer.html", steer_page_html(in.title, steer_state_json(r, steer_picture(r, LiveJobOptions{}))));
  }
  std::string log;
  for (const auto& line : r.log) log += line + "\n";
  files.emplace_back("job.log", log);
  return files;
}

const std::vector<std::string>& job_file_names() {
  static const std::vector<std::string> names{"calibration.json", "reference.json", "survey.csv", "interference.json",
                                              "fixes.csv", "model.csv", "path.csv", "as-built.csv", "as-built.geojson", "as-built.kml",
                                              "as-built.dxf", "as-built.xml", "report.html", "steer.html", "job.log"};
  return names;
}

void check_job_out_dir(const JobSpec& job, const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> inputs{job.source, job.procedure, job.calibration, job.thermal, job.reference,
                                            job.bha, job.stations, job.model, job.plan};
  for (const auto& c : job.coils) inputs.push_back(c.log);
  std::vector<std::filesystem::path> outputs;
  for (const auto& name : job_file_names()) outputs.push_back(dir / name);
  check_distinct_paths(inputs, outputs);
}

void write_job_out_dir(const JobResult& r, const std::filesystem::path& dir, bool report, const std::string& generated,
                       const std::function<bool()>& proceed) {
  check_job_out_dir(r.job, dir);
  write_out_dir(dir, job_files(r, report, generated), job_file_names(), proceed);
}

}  // namespace hddcal
