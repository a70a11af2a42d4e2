// Python bindings: the crossing as one job, and simulated jobs of raw recordings.
#include "convert.hpp"
#include "hddcal/io/atomic_output.hpp"
#include "hddcal/io/job_spec.hpp"
#include "hddcal/job/job.hpp"
#include "hddcal/output/job_report.hpp"
#include "hddcal/simulation/job_simulation.hpp"

namespace hddcal::python {

namespace {

/// job()'s result: the path (path()'s keys), the coils' verdicts, the run's log lines.
py::dict job_dict(const JobResult& r) {
  py::dict d = path_dict(r.stations, r.path, r.fixes);
  py::list coils;
  const std::vector<FixVerdict> verdicts = job_fix_verdicts(r);
  std::size_t v = 0;
  for (std::size_t c = 0; c < r.coils.size(); ++c) {
    py::dict x;
    x["log"] = r.job.coils[c].log.string();
    x["md_m"] = r.job.coils[c].md_m;
    if (r.coils[c].fix) {
      x["rel_N"] = to_array(std::vector<Eigen::Vector3d>{r.coils[c].fix->rel_N}).attr("reshape")(3);
      x["rel_covariance_N"] = to_array(std::vector<Eigen::Matrix3d>{r.coils[c].fix->rel_covariance_N}).attr("reshape")(3, 3);
      x["used"] = verdicts[v].used;
      x["normalised_residual"] = verdicts[v].normalised_residual;
      x["reason"] = verdicts[v].reason;
      ++v;
    }
    coils.append(x);
  }
  d["coils"] = coils;
  py::list log;
  for (const auto& line : r.log) log.append(line);
  d["log"] = log;
  d["declination_deg"] = rad2deg(r.reference.declination_rad);
  return d;
}

}  // namespace

void bind_job(py::module_& m) {
  m.def("job", [](const py::object& job, const py::object& out_dir, bool report, const std::string& method) {
        if (method != "ml" && method != "paper") throw ArgumentError("method: ml or paper, not '" + method + "'");
        const JobSpec spec = read_job_spec(path_of(job));
        if (!out_dir.is_none()) check_job_out_dir(spec, path_of(out_dir));
        JobOptions o;
        o.calibration.method = method == "paper" ? Method::Paper : Method::Ml;
        JobResult r;
        {
          py::gil_scoped_release nogil;
          r = run_job(spec, o);
        }
        if (!out_dir.is_none()) {
          write_job_out_dir(r, path_of(out_dir), report, "Python hddcal.job()");
        }
        return job_dict(r); },
        py::arg("job"), py::arg("out_dir") = py::none(), py::kw_only(), py::arg("report") = false,
        py::arg("method") = "ml",
        R"doc(The crossing as one job (docs/job.md): JOB.json (hddcal.job.v1) from the unit's raw
recordings to the fused path, the same call as `hddcal job`.

job: the path of JOB.json (its files relative to its folder).
out_dir: where to write OUT_DIR's files (calibration.json, reference.json, survey.csv,
interference.json, fixes.csv, model.csv, path.csv, job.log; report.html with report=True), all
or none; None: nothing written.
method: the calibration method of the procedure, "ml" or "paper".
Returns path()'s dict of the fused path (position_N in the path frame: true north, east, TVD
from the tie-on; survey_position_N the survey alone) with coils (per coil its log, md_m,
rel_N and rel_covariance_N in true north, used, normalised_residual, reason), log (the run's
lines) and declination_deg.)doc");

  m.def("simulate_job", [](const py::object& folder, std::uint64_t seed, int poles, const py::object& heading_deg) {
        JobSimSpec spec;
        spec.seed = seed;
        spec.poles = poles;
        if (!heading_deg.is_none()) spec.heading_true_deg = heading_deg.cast<double>();
        const SimulatedJob sim = simulate_job(spec);
        write_simulated_job(sim, path_of(folder));
        std::vector<Eigen::Vector3d> truth;
        for (const auto& s : sim.truth.stations) truth.push_back(s.position_N);
        py::dict d;
        d["job"] = (std::filesystem::path(path_of(folder)) / "job.json").string();
        d["truth_position_N"] = to_array(truth);
        d["declination_deg"] = sim.truth.declination_deg;
        return d; },
        py::arg("folder"), py::kw_only(), py::arg("seed") = 1, py::arg("poles") = -1, py::arg("heading_deg") = py::none(),
        R"doc(Writes a simulated job of raw recordings into `folder` (`hddcal simulate --job`): a
misaligned unit's procedure, a crossing at a random site (its local field within the WMM's σ),
the unit's station readings with the BHA's interference (poles: 0, 1, 2; -1 drawn), surface
coils every 150 m with their tracking logs, job.json and truth.json.
Returns a dict: job (the path of job.json), truth_position_N (n, 3; m) per station,
declination_deg (the site's true one).)doc");
}

}  // namespace hddcal::python
