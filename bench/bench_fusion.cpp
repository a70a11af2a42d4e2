// Path fusion's cost against the path and the fixes: the ISCWSA MWD Rev5 model (35 terms) along
// an HDD-like path of n stations 9.6 m apart, a coil fix every n/m stations (m fixes); the
// survey's own propagation included. Asked: ≤ 1 s for 10,000 stations with 100 fixes, and for
// 1,000 fixes. The fusion is a smoother over the stations (a state of d = S + 3 + 2R amplitudes):
// each pass costs O((n + m) d²), and a clean set of fixes takes three passes (the survey-alone
// test, the leave-one-out test, the stations), so time grows linearly in n and in m.
#include <benchmark/benchmark.h>

#include "hdd_path.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/borepath/path_pipeline.hpp"

namespace {

using hddcal::bench::hdd_path;

/// m fixes spread along the path, each a coil 15 m above the unit, consistent with the survey.
std::vector<hddcal::PathFix> fixes_along(const std::vector<hddcal::BoreStation>& st, std::size_t m) {
  const auto p = hddcal::minimum_curvature(st);
  std::vector<hddcal::PathFix> out;
  for (std::size_t i = 1; i <= m; ++i) {
    const std::size_t k = i * (st.size() - 1) / m;
    hddcal::PathFix f;
    f.md_m = st[k].md_m;
    f.rel_N = Eigen::Vector3d(0.5, 3.0, -15.0);
    f.coil_N = p[k] + f.rel_N + Eigen::Vector3d(0.01, -0.02, 0.01);
    f.rel_covariance_N = Eigen::Vector3d(0.03, 0.03, 0.02).cwiseAbs2().asDiagonal();
    f.coil_sigma_m = 0.02;
    out.push_back(f);
  }
  return out;
}

void BM_PathFusion(benchmark::State& state) {
  const auto stations = hdd_path(static_cast<std::size_t>(state.range(0)));
  const auto fixes = fixes_along(stations, static_cast<std::size_t>(state.range(1)));
  const hddcal::ErrorModel model = hddcal::builtin_rev5_model();
  const hddcal::SiteReference ref;
  hddcal::BorePathOptions o;
  o.uncertainty = hddcal::options_for(model);
  o.uncertainty.per_source = false;
  for (auto _ : state) benchmark::DoNotOptimize(hddcal::compute_bore_path(stations, model, ref, o, {}, fixes));
  state.counters["stations"] = static_cast<double>(state.range(0));
  state.counters["fixes"] = static_cast<double>(state.range(1));
}
BENCHMARK(BM_PathFusion)
    ->Args({105, 7})
    ->Args({1050, 10})
    ->Args({10500, 10})
    ->Args({10000, 100})
    ->Args({10000, 300})
    ->Args({2000, 1000})
    ->Args({10000, 1000})
    ->Unit(benchmark::kMillisecond);

}  // namespace
