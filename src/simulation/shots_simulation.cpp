#include "hddcal/simulation/shots_simulation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <random>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "simulation/sim_frames.hpp"

namespace hddcal {

SimulatedShots simulate_reference_shots(const SimulationSpec& unit, const ReferenceShotsSpec& spec) {
  if (spec.spots < 1 || spec.shots_per_direction < 1) throw ArgumentError("reference shots: at least one spot and one shot");
  check_simulated_count(static_cast<double>(spec.spots) * spec.shots_per_direction, kMaxSimulatedItems, "reference shots");
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  const double H = unit.field_W_nT.head<2>().norm(), Z = unit.field_W_nT.z();
  SimulatedShots out;
  out.csv = spec.shot_interval_s > 0 ? "station,direction,time_utc" : "station,direction";
  int shot = 0;
  for (const auto& t : unit.triads) out.csv += fmt::format(",{0}_x,{0}_y,{0}_z", t.name);
  out.csv += '\n';
  for (int p = 0; p < spec.spots; ++p) {
    const bool steel = p == spec.steel_spot;
    const double D = (spec.declination_deg + (steel ? spec.steel_deg : 0.0)) * kDeg;
    const double grow = steel ? (std::hypot(H, Z) + spec.steel_nT) / std::hypot(H, Z) : 1.0;
    const Eigen::Vector3d field_N = grow * Eigen::Vector3d(H * std::cos(D), H * std::sin(D), Z);
    for (const bool forward : {true, false})
      for (int s = 0; s < spec.shots_per_direction; ++s) {
        const double A = (spec.line_azimuth_deg + (forward ? 0.0 : 180.0) + spec.housing_sigma_deg * N01(rng)) * kDeg;
        const double R = (360.0 * (s + (forward ? 0.0 : 0.5)) / spec.shots_per_direction) * kDeg;
        const Eigen::Matrix3d C = detail::housing_from_nav(A, 0.2 * kDeg * N01(rng), R);
        out.csv += fmt::format("spot{},{}", p + 1, forward ? "forward" : "back");
        const double time = spec.start_utc_s + shot * spec.shot_interval_s;
        if (spec.shot_interval_s > 0) out.csv.append(1, ',').append(format_iso_utc(time));
        ++shot;
        // The field then: the base station's change since the epoch added (true north, east, down).
        const Eigen::Vector3d varied =
            spec.field_variation && spec.shot_interval_s > 0
                ? Eigen::Vector3d(field_N + field_variation_nT(*spec.field_variation,
                                                               spec.variation_epoch_utc_s.value_or(spec.start_utc_s), time))
                : field_N;
        for (const auto& t : unit.triads) {
          const bool acc = t.kind == TriadKind::Accelerometer;
          const Eigen::Vector3d f_H = C * (acc ? Eigen::Vector3d(0, 0, unit.gravity_mg) : varied);
          const double sigma = acc ? unit.acc_noise_mg : unit.mag_noise_nT;
          Eigen::Vector3d m = detail::sensor_from_housing(t.misalignment_deg * kDeg) * f_H + t.offset;
          for (int i = 2; i >= 0; --i) m[i] += sigma * N01(rng);
          out.csv += fmt::format(",{:.4f},{:.4f},{:.4f}", m[0], m[1], m[2]);
        }
        out.csv += '\n';
      }
  }
  return out;
}

}  // namespace hddcal
