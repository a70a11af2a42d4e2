// The separation's closest-approach search (navigation/borepath/separation.hpp): two wells of n
// stations each, 9.6 m apart, parallel 5 m apart (every reference point near the offset: the
// usual worst of the search's geometries). Asked: 10,000 × 10,000 stations within 1 s, linear in
// the stations (the offset's closest point by a tree of bounding spheres, log n a query; the
// reference sampled every 0.5 m). The paths' covariances are made once, outside the timing.
#include <benchmark/benchmark.h>

#include "hdd_path.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"
#include "hddcal/navigation/borepath/separation.hpp"

namespace {

void BM_Separation(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const auto st = hddcal::bench::hdd_path(n);
  const hddcal::ErrorModel model = hddcal::builtin_rev5_model();
  hddcal::BorePathOptions po;
  po.uncertainty = hddcal::options_for(model);
  po.uncertainty.per_source = false;
  hddcal::TieOn ref, off;
  ref.station = st.front(), off.station = st.front();
  off.position_N = Eigen::Vector3d(0.0, 0.0, 5.0);  // 5 m below
  po.tie_on = ref;
  const hddcal::WellArcs a = hddcal::well_arcs(st, hddcal::compute_bore_path(st, model, {}, po), ref);
  po.tie_on = off;
  const hddcal::WellArcs b = hddcal::well_arcs(st, hddcal::compute_bore_path(st, model, {}, po), off);
  const hddcal::SeparationOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::separation(a, b, o));
  state.counters["stations"] = static_cast<double>(2 * n);
}

}  // namespace

BENCHMARK(BM_Separation)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
