// The driller's screen: from a new station appended to the stations recording to the updated
// state (LiveJob::refresh: the snapshot, the job on it with the calibration kept, the steer
// picture), against the bore's length. Asked: ≤ 100 ms at 1,000 stations, ≤ 300 ms at 10,000.
// A coil every 100 m; each iteration appends one row (the rows alternate between the last two).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hddcal/job/live_job.hpp"
#include "job_folder.hpp"

namespace {

void BM_LiveJobNewStation(benchmark::State& state) {
  const hddcal::bench::JobFolder folder(6, state.range(0), 100.0, "live");
  const std::filesystem::path& dir = folder.dir;
  std::string rows;
  {
    std::ifstream in(dir / "stations.csv");
    rows.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t cut = rows.rfind('\n', rows.size() - 2) + 1;  // without the last row
  hddcal::LiveJob live(dir / "job.json", {});
  live.refresh();  // the first state: the calibration made once
  bool whole = true;
  for (auto _ : state) {
    state.PauseTiming();
    std::ofstream(dir / "stations.csv", std::ios::trunc) << (whole ? rows : rows.substr(0, cut));
    whole = !whole;
    state.ResumeTiming();
    benchmark::DoNotOptimize(live.refresh());
  }
  state.counters["stations"] = live.result() ? static_cast<double>(live.result()->stations.size()) : 0.0;
}
BENCHMARK(BM_LiveJobNewStation)->Arg(105)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
