// The driller's screen: from a new station appended to the stations recording to the updated
// state (LiveJob::refresh: the snapshot, the state taken on by extend_job, the steer picture),
// against the bore's length. Asked: ≤ 100 ms at 1,000 stations, ≤ 300 ms at 10,000. A coil
// every 100 m; each iteration appends one row (the refit, which the growth of a tenth calls for,
// not within these few rows). `extended` 1: every refresh took the state on.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hddcal/job/live_job.hpp"
#include "job_folder.hpp"

namespace {

void BM_LiveJobNewStation(benchmark::State& state) {
  const hddcal::bench::JobFolder folder(6, state.range(0), 100.0, "live");
  const std::filesystem::path& dir = folder.dir;
  std::vector<std::string> lines;
  {
    std::ifstream in(dir / "stations.csv");
    for (std::string l; std::getline(in, l);) lines.push_back(l + "\n");
  }
  // The job drilled but its last rows; each iteration one row more, appended.
  constexpr std::size_t kRows = 8;
  std::size_t have = lines.size() - kRows;
  {
    std::ofstream out(dir / "stations.csv", std::ios::trunc);
    for (std::size_t k = 0; k < have; ++k) out << lines[k];
  }
  hddcal::LiveJobOptions o;
  o.refit_in_background = false;
  hddcal::LiveJob live(dir / "job.json", o);
  live.refresh();  // the first state: the calibration made once, the job run
  bool extended = true;
  for (auto _ : state) {
    state.PauseTiming();
    if (have == lines.size()) state.SkipWithError("out of rows");
    std::ofstream(dir / "stations.csv", std::ios::app) << lines[have++];
    state.ResumeTiming();
    benchmark::DoNotOptimize(live.refresh());
    extended = extended && live.extended();
  }
  state.counters["stations"] = live.result() ? static_cast<double>(live.result()->stations.size()) : 0.0;
  state.counters["extended"] = extended ? 1.0 : 0.0;
}
BENCHMARK(BM_LiveJobNewStation)->Arg(105)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
