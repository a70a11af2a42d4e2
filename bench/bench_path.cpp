// The bore path's cost against the number of stations: the ISCWSA MWD Rev5 model (35 terms)
// along an HDD-like path of n stations, 9.6 m apart (the usual crossing: ~100 stations;
// 10× and 100× that). Linear in n × terms: one pass per term.
#include <benchmark/benchmark.h>

#include "hddcal/core/rotation.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"

namespace {

std::vector<hddcal::BoreStation> hdd_path(std::size_t n) {
  std::vector<hddcal::BoreStation> s;
  for (std::size_t k = 0; k < n; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(n - 1);
    s.push_back({9.6 * static_cast<double>(k), hddcal::deg2rad(78.0 + 22.0 * f), hddcal::deg2rad(90.0 + 5.0 * std::sin(6.0 * f)), ""});
  }
  return s;
}

void BM_PathUncertainty(benchmark::State& state) {
  const auto stations = hdd_path(static_cast<std::size_t>(state.range(0)));
  const hddcal::ErrorModel model = hddcal::builtin_rev5_model();
  const hddcal::SiteReference ref;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::path_uncertainty(stations, model, ref, hddcal::options_for(model)));
  state.SetComplexityN(state.range(0));
  state.counters["stations"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_PathUncertainty)->Arg(105)->Arg(1050)->Arg(10500)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

}  // namespace
