#include "hddcal/simulation/montecarlo.hpp"

#include <mutex>
#include <optional>
#include <thread>

#include "estimation/estimators.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/estimation/calibrate.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {
namespace {

/// The estimator's parameter layout of a simulated truth, for the Cramér–Rao bound.
MlParameters ml_parameters(const SimulatedParameters& t) {
  MlParameters p;
  p.angles = t.angles;
  p.offsets = t.offsets;
  p.fields = t.fields;
  p.roll = t.roll;
  p.azimuth = t.azimuth;
  p.tilt = t.tilt;
  return p;
}

struct RunResult {
  bool done = false;
  std::optional<Eigen::MatrixXd> crb_var;  // rad²; unset where the information is singular
  std::vector<std::optional<Eigen::MatrixXd>> error, sigma;  // per method, rad
};

/// One run: simulate with seed + i, the Cramér–Rao bound at the truth, every method.
RunResult run_once(const MonteCarloOptions& options, int i) {
  SimulationSpec spec = options.conditions;
  const std::uint64_t seed = options.seed + static_cast<std::uint64_t>(i);
  spec.triads = simulation_preset(options.preset, seed).triads;
  spec.seed = seed;
  const Simulation sim = simulate_procedure(spec);
  const std::size_t nt = sim.recording.triads.size();
  RunResult r;
  std::vector<double> sigma;
  for (const auto& t : sim.recording.triads)
    sigma.push_back(t.kind == TriadKind::Accelerometer ? spec.acc_noise_mg : spec.mag_noise_nT);
  try {
    const Eigen::MatrixXd crb = cramer_rao_angles(sim.recording, ml_parameters(sim.truth.parameters), sigma);
    Eigen::MatrixXd var(static_cast<Eigen::Index>(nt), 3);
    for (std::size_t k = 0; k < nt; ++k)
      for (int a = 0; a < 3; ++a) var(k, a) = crb(3 * k + a, 3 * k + a);
    r.crb_var = var;
  } catch (const Interrupted&) {
    throw;
  } catch (const Error&) {
  }
  for (const Method m : options.methods) {
    try {
      CalibrationOptions co;
      co.method = m;
      const Calibration cal = calibrate(sim.recording, co);
      Eigen::MatrixXd err(nt, 3), sig(nt, 3);
      for (std::size_t k = 0; k < nt; ++k) {
        const auto& t = cal.triads[k];
        for (int a = 0; a < 3; ++a) err(k, a) = wrap_pi(t.angles_rad[a] - sim.truth.parameters.angles[k][a]);
        sig.row(k) = t.sigma_rad().value().transpose();
      }
      r.error.emplace_back(err);
      r.sigma.emplace_back(sig);
    } catch (const Error&) {
      r.error.emplace_back(std::nullopt);
      r.sigma.emplace_back(std::nullopt);
    }
  }
  r.done = true;
  return r;
}

/// The statistics of one method over the completed runs.
MethodStats method_stats(const std::vector<RunResult>& results, std::size_t m, Method method, Eigen::Index nt) {
  Eigen::MatrixXd sq = Eigen::MatrixXd::Zero(nt, 3), sum = sq, cover = sq;
  MethodStats s;
  s.method = method;
  for (const auto& r : results) {
    if (!r.done) continue;
    if (!r.error[m]) {
      ++s.failures;
      continue;
    }
    ++s.completed;
    const auto& e = *r.error[m];
    sq += e.cwiseAbs2();
    sum += e;
    cover += (e.cwiseAbs().array() <= 2.0 * r.sigma[m]->array()).cast<double>().matrix();
  }
  const double n = std::max(1, s.completed), d = rad2deg(1.0);
  s.rms_deg = (sq / n).cwiseSqrt() * d;
  s.bias_deg = sum / n * d;
  s.coverage = cover / n;
  return s;
}

}  // namespace

void MonteCarloOptions::validate() const {
  if (runs < 1) throw ArgumentError("montecarlo: runs must be at least 1");
  if (threads < 1) throw ArgumentError("montecarlo: at least one thread");
  if (methods.empty()) throw ArgumentError("montecarlo: no method to evaluate");
}

MonteCarloResult run_montecarlo(const MonteCarloOptions& options,
                                const std::function<void(int, int)>& progress,
                                const std::atomic<bool>* stop) {
  options.validate();
  {  // the conditions checked once, in the caller's thread (the simulator throws ArgumentError)
    SimulationSpec spec = options.conditions;
    spec.triads = simulation_preset(options.preset, options.seed).triads;
    simulate_procedure(spec);
  }
  std::vector<RunResult> results(static_cast<std::size_t>(options.runs));
  std::atomic<int> next{0}, done{0};
  auto work = [&]() {
    while (!(stop && stop->load())) {
      const int i = next.fetch_add(1);
      if (i >= options.runs) break;
      results[static_cast<std::size_t>(i)] = run_once(options, i);
      const int d = done.fetch_add(1) + 1;
      if (progress) progress(d, options.runs);
    }
  };
  std::vector<std::thread> pool;
  const int nthreads = std::max(1, options.threads);
  for (int t = 1; t < nthreads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();

  MonteCarloResult out;
  out.runs_requested = options.runs;
  for (const auto& t : simulation_preset(options.preset, options.seed).triads) out.triads.push_back(t.name);
  const auto nt = static_cast<Eigen::Index>(out.triads.size());
  out.crb_deg = Eigen::MatrixXd::Zero(nt, 3);
  int with_crb = 0;
  for (const auto& r : results) {
    if (!r.done) continue;
    ++out.runs_completed;
    if (r.crb_var) out.crb_deg += *r.crb_var, ++with_crb;
  }
  out.crb_failures = out.runs_completed - with_crb;
  out.stopped = out.runs_completed < options.runs;
  if (with_crb > 0) out.crb_deg = (out.crb_deg / with_crb).cwiseSqrt() * rad2deg(1.0);
  for (std::size_t m = 0; m < options.methods.size(); ++m)
    out.methods.push_back(method_stats(results, m, options.methods[m], nt));
  return out;
}

}  // namespace hddcal
