// hddcal job JOB.json -o OUT_DIR [--report] [--method ml|paper]
#include <fmt/format.h>

#include <filesystem>
#include <system_error>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/job_spec.hpp"
#include "hddcal/job/job.hpp"
#include "hddcal/output/job_report.hpp"

namespace hddcal::cli {
namespace {

struct JobArgs {
  std::string job, out_dir, method = "ml";
  bool report = false, quiet = false;
};

int run_job_command(const JobArgs& a) {
  set_current_input(a.job);
  const JobSpec spec = read_job_spec(a.job);
  JobOptions o;
  o.calibration.method = a.method == "paper" ? Method::Paper : Method::Ml;
  o.read = cli_read_options();
  o.fusion.stop = interrupt_flag();
  // Inputs are never outputs: OUT_DIR's files must not be any of the job's (refused before work).
  check_job_out_dir(spec, a.out_dir);
  const JobResult r = run_job(spec, o);
  throw_if_interrupted();
  write_job_out_dir(r, a.out_dir, a.report, generated_line("job"), [] { return !interrupted(); });
  if (!a.quiet)
    for (const auto& line : r.log) fmt::print("{}\n", line);
  return 0;
}

}  // namespace

Action add_job(CLI::App& app) {
  auto a = std::make_shared<JobArgs>();
  app.add_option("job", a->job, "the job (JSON, hddcal.job.v1, docs/job.md): the unit's recordings and the site")->required();
  app.add_option("-o,--output", a->out_dir,
                 "the folder of the results: calibration, reference, survey, interference, fixes, model, path, job.log")
      ->required();
  app.add_flag("--report", a->report, "also write report.html: the calibration, the run's interference, the coils, the path");
  app.add_option("--method", a->method, "calibration method of the procedure: ml (the default) or paper")
      ->check(CLI::IsMember({"ml", "paper"}))
      ->capture_default_str();
  app.add_flag("-q,--quiet", a->quiet, "print nothing on success");
  return [a]() { return run_job_command(*a); };
}

}  // namespace hddcal::cli
