// The whole job's cost against the crossing's size (run_job on simulate_job's files): the
// calibration, the reference, the survey with the run's interference estimate, every coil's log
// demodulated and located, the unit's own model with its course scale, the fused path. Asked:
// a job of 10,000 stations and 100 coils ≤ 10 s on 2 cores. Sizes: the standard 1 km crossing
// (105 stations, 6 coils), 10× and 100× its stations with a coil every 100 m.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "hddcal/io/job_spec.hpp"
#include "hddcal/job/job.hpp"
#include "hddcal/simulation/job_simulation.hpp"
#include "job_folder.hpp"

namespace {

void BM_Job(benchmark::State& state) {
  const double length = static_cast<double>(state.range(0)) * 9.6 * 0.99;
  const hddcal::bench::JobFolder folder(5, state.range(0), length / static_cast<double>(state.range(1) + 1), "job");
  const hddcal::JobSpec job = hddcal::read_job_spec(folder.dir / "job.json");
  std::size_t stations = 0, coils = 0;
  for (auto _ : state) {
    const hddcal::JobResult r = hddcal::run_job(job);
    stations = r.stations.size(), coils = r.fixes.size();
    benchmark::DoNotOptimize(r.path.position_N().back());
  }
  state.counters["stations"] = static_cast<double>(stations);
  state.counters["coils"] = static_cast<double>(coils);
}
BENCHMARK(BM_Job)->Args({105, 6})->Args({1050, 10})->Args({10500, 100})->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
