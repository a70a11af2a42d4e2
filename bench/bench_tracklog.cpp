// Reading and demodulating raw tracking logs: the shared synchronous log (12 epochs of 5 s at
// 200 Hz, 1.5 MB) repeated ×1, ×10, ×100 (epochs renumbered), so that the rate and the
// memory can be seen against the size. Bytes/s is the file's size over the time of the pass.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "hddcal/io/tracking_log.hpp"
#include "hddcal/navigation/tracking/demodulation.hpp"

namespace {

const std::filesystem::path kLog = std::filesystem::path(HDDCAL_TEST_DATA) / "paper-unit.tracklog.csv";

/// The shared log repeated `times` times, its epoch column made unique per copy.
std::filesystem::path repeated_log(int times) {
  const auto path = std::filesystem::temp_directory_path() / ("hddcal_bench_tracklog_" + std::to_string(times) + ".csv");
  if (std::filesystem::exists(path)) return path;
  std::ifstream in(kLog);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  std::ofstream out(path, std::ios::binary);
  out << header << '\n';
  for (int t = 0; t < times; ++t)
    for (const auto& r : rows) {
      // time_s,epoch,...: the epoch becomes "copy.epoch".
      const auto c1 = r.find(','), c2 = r.find(',', c1 + 1);
      out << r.substr(0, c1 + 1) << t << '.' << r.substr(c1 + 1, c2 - c1 - 1) << r.substr(c2) << '\n';
    }
  return path;
}

void BM_ReadTrackingLog(benchmark::State& state) {
  const auto path = repeated_log(static_cast<int>(state.range(0)));
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(path));
  for (auto _ : state) {
    std::size_t samples = 0;
    hddcal::read_tracking_log(path, 0.0, [](const std::vector<hddcal::Triad>&, bool) {},
                              [&](const hddcal::EpochSamples& e) { samples += e.time_s.size(); });
    benchmark::DoNotOptimize(samples);
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_ReadTrackingLog)->Arg(1)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_DemodulateTrackingLog(benchmark::State& state) {
  const auto path = repeated_log(static_cast<int>(state.range(0)));
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(path));
  for (auto _ : state) {
    std::vector<hddcal::Triad> triads;
    double sum = 0;
    hddcal::read_tracking_log(path, 0.0, [&](const std::vector<hddcal::Triad>& t, bool) { triads = t; },
                              [&](const hddcal::EpochSamples& e) {
                                sum += hddcal::demodulate_epoch(triads, e, {}, path.string()).coil[0].x();
                              });
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_DemodulateTrackingLog)->Arg(1)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
