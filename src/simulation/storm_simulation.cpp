#include "hddcal/simulation/storm_simulation.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "hddcal/core/errors.hpp"

namespace hddcal {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kWaves = 48;

/// One sinusoid of the disturbance: its period (s), phase and amplitude per component.
struct Wave {
  double period_s, phase;
  Eigen::Vector3d amplitude;
};

/// The ring current's depression (nT) and the disturbance's envelope (0…1) at `t_h` hours after
/// the onset: the main phase as sin² to its depth, the recovery exponential.
std::pair<double, double> storm_phase(const StormSpec& s, double t_h) {
  if (t_h < 0) return {0.0, 0.05};
  if (t_h < s.main_phase_h) {
    const double u = std::sin(0.5 * std::numbers::pi * t_h / s.main_phase_h);
    return {s.dst_nT * u * u, 1.0};
  }
  const double decay = std::exp(-(t_h - s.main_phase_h) / s.recovery_h);
  return {s.dst_nT * decay, std::max(0.05, decay)};
}

}  // namespace

void StormSpec::validate() const {
  const auto finite = {start_utc_s, hours, interval_s, onset_h, commencement_nT, dst_nT, main_phase_h, recovery_h,
                       disturbance_nT, quiet_nT, latitude_deg, longitude_deg, baseline_north_nT, baseline_east_nT,
                       baseline_down_nT};
  for (double v : finite)
    if (!std::isfinite(v)) throw ArgumentError("storm: every number must be finite");
  if (!(hours > 0 && hours <= 31 * 24)) throw ArgumentError("storm: the record's length lies in (0, 744] h");
  if (!(interval_s >= 1 && interval_s <= 3600)) throw ArgumentError("storm: the samples' interval lies in 1 … 3600 s");
  if (hours * 3600.0 / interval_s > 3.0e6) throw ArgumentError("storm: more than 3 million samples");
  if (!(dst_nT <= 0 && dst_nT >= -2000)) throw ArgumentError("storm: Dst lies in −2000 … 0 nT (the ring current depresses H)");
  if (!(main_phase_h > 0 && recovery_h > 0)) throw ArgumentError("storm: the main phase and the recovery last > 0 h");
  if (!(disturbance_nT >= 0 && quiet_nT >= 0 && commencement_nT >= 0)) throw ArgumentError("storm: the amplitudes are ≥ 0 nT");
  if (!(std::abs(latitude_deg) <= 90)) throw ArgumentError("storm: the latitude lies within ±90°");
  if (code.empty() || code.size() > 3) throw ArgumentError("storm: the station's code has 1–3 letters");
}

BaseStationRecord synthetic_storm(const StormSpec& s) {
  s.validate();
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Wave> waves;
  // Periods log-uniform in 5–120 min; each component's amplitudes give its σ over the waves
  // (a sinusoid of amplitude a has σ a/√2).
  const Eigen::Vector3d weight(1.0, 0.8, 0.5);
  for (int i = 0; i < kWaves; ++i) {
    const double period = 300.0 * std::pow(24.0, unit(rng));
    const double phase = kTwoPi * unit(rng);
    const Eigen::Vector3d a = s.disturbance_nT * std::sqrt(2.0 / kWaves) * weight;
    waves.push_back({period, phase, a});
  }
  BaseStationRecord r;
  r.source = "synthetic storm";
  r.station = "synthetic storm", r.code = s.code;
  r.latitude_deg = s.latitude_deg, r.longitude_deg = s.longitude_deg;
  r.reported = "XYZF", r.data_type = "variation";
  r.interval_s = s.interval_s;
  const auto n = static_cast<std::size_t>(std::floor(s.hours * 3600.0 / s.interval_s)) + 1;
  const Eigen::Vector3d baseline(s.baseline_north_nT, s.baseline_east_nT, s.baseline_down_nT);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = s.start_utc_s + static_cast<double>(i) * s.interval_s;
    // Sq: a bump about local noon (local solar time from the longitude).
    const double local_h = std::fmod(std::fmod(t / 3600.0 + s.longitude_deg / 15.0, 24.0) + 24.0, 24.0);
    const double bump = std::exp(-0.5 * std::pow((local_h - 12.0) / 3.0, 2));
    const Eigen::Vector3d sq = s.quiet_nT * bump * Eigen::Vector3d(-1.0, 0.6, 0.4);
    const double since_h = (t - s.start_utc_s) / 3600.0 - s.onset_h;
    const auto [ring, envelope] = storm_phase(s, since_h);
    const double commencement = since_h >= 0 ? s.commencement_nT * (1.0 - std::exp(-since_h * 60.0 / 2.0)) *
                                                   std::exp(-since_h / s.main_phase_h)
                                             : 0.0;
    Eigen::Vector3d disturbance = Eigen::Vector3d::Zero();
    for (const Wave& w : waves) disturbance += w.amplitude * std::sin(kTwoPi * t / w.period_s + w.phase);
    // The horizontal field's change along the baseline's horizontal direction; Z a tenth of it.
    const Eigen::Vector3d h = Eigen::Vector3d(baseline.x(), baseline.y(), 0.0).normalized();
    Eigen::Vector3d b = baseline + sq + (ring + commencement) * h + Eigen::Vector3d(0, 0, 0.1 * ring) + envelope * disturbance;
    r.time_s.push_back(t);
    r.field_NED_nT.push_back(b);
    r.total_nT.push_back(b.norm());
  }
  return r;
}

}  // namespace hddcal
