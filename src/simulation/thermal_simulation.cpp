#include "hddcal/simulation/thermal_simulation.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <cmath>
#include <random>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/thermal.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/simulation/random.hpp"
#include "simulation/sim_frames.hpp"

namespace hddcal {
namespace {

/// Σ_n c(i, n−1) ΔTⁿ per axis.
Eigen::Vector3d drift_polynomial(const Eigen::Matrix3d& c, double dT) {
  return c.col(0) * dT + c.col(1) * dT * dT + c.col(2) * dT * dT * dT;
}

/// The readings of every triad of a unit in the housing field of `H_N` (gravity and `field_N`)
/// at temperature T.
struct DriftingUnit {
  const ThermalSimSpec& spec;
  std::vector<Eigen::Matrix3d> C;
  std::mt19937_64& rng;
  std::normal_distribution<double> N01{0.0, 1.0};

  std::vector<Eigen::Vector3d> read(const Eigen::Matrix3d& H_N, const Eigen::Vector3d& field_N, double T) {
    std::vector<Eigen::Vector3d> out;
    const double dT = T - spec.reference_c;
    for (std::size_t k = 0; k < spec.unit.triads.size(); ++k) {
      const SimTriad& t = spec.unit.triads[k];
      const bool acc = t.kind == TriadKind::Accelerometer;
      const Eigen::Vector3d f_N = acc ? Eigen::Vector3d(0, 0, spec.unit.gravity_mg) : field_N;
      const double sigma = acc ? spec.unit.acc_noise_mg : spec.unit.mag_noise_nT;
      Eigen::Vector3d m = C[k] * (H_N * f_N);
      if (!spec.drift.empty()) {
        const TriadDrift& d = spec.drift[k];
        m = m.cwiseProduct(Eigen::Vector3d::Ones() + drift_polynomial(d.sensitivity_per_c, dT)) +
            drift_polynomial(d.offset_per_c, dT);
      }
      out.push_back(m + t.offset + sigma * draw_vector<3>(N01, rng));
    }
    return out;
  }
};

void check_spec(const ThermalSimSpec& s) {
  if (!s.drift.empty() && s.drift.size() != s.unit.triads.size())
    throw ArgumentError("thermal simulation: one drift per triad of the unit");
  for (const auto& v : {std::vector<double>{s.reference_c}, s.chamber_c, s.station_c})
    for (double T : v)
      if (!(T >= kMinPlausibleTemperatureC && T <= kMaxPlausibleTemperatureC))
        throw ArgumentError(fmt::format("thermal simulation: {:g} °C is outside {:g} … {:g} °C", T,
                                        kMinPlausibleTemperatureC, kMaxPlausibleTemperatureC));
  if (s.shots_per_temperature < 1 || s.stations_per_temperature < 0 || s.chamber_c.empty())
    throw ArgumentError("thermal simulation: at least one chamber temperature and one shot per temperature");
  check_simulated_count(static_cast<double>(s.shots_per_temperature) * static_cast<double>(s.chamber_c.size()),
                        kMaxSimulatedItems, "thermal simulation: the chamber's shots");
  check_simulated_count(static_cast<double>(s.stations_per_temperature) * static_cast<double>(s.station_c.size()),
                        kMaxSimulatedItems, "thermal simulation: the stations");
}

nlohmann::ordered_json matrix_json(const Eigen::Matrix3d& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return rows;
}

std::string truth_json(const ThermalSimSpec& spec, const SimulatedThermal& out) {
  nlohmann::ordered_json j;
  j["format"] = "hddcal.thermal-truth.v1";
  j["reference_c"] = spec.reference_c;
  nlohmann::ordered_json drift = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < spec.unit.triads.size(); ++k) {
    const TriadDrift d = spec.drift.empty() ? TriadDrift{} : spec.drift[k];
    drift[spec.unit.triads[k].name] = {{"offset_per_c", matrix_json(d.offset_per_c)},
                                       {"sensitivity_per_c", matrix_json(d.sensitivity_per_c)}};
  }
  j["drift"] = drift;
  nlohmann::ordered_json st = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < out.stations.size(); ++i) {
    const auto& s = out.stations[i];
    st.push_back({{"station", i}, {"temperature_c", s.temperature_c}, {"azimuth_deg", s.azimuth_deg},
                  {"pitch_deg", s.pitch_deg}, {"roll_deg", s.roll_deg}, {"inclination_deg", 90.0 + s.pitch_deg}});
  }
  j["stations"] = st;
  j["unit"] = nlohmann::ordered_json::parse(truth_to_json(out.procedure));
  return j.dump(1);
}

}  // namespace

std::vector<TriadDrift> thermal_drift_preset(const SimulationSpec& unit, double scale, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<TriadDrift> out;
  for (const auto& t : unit.triads) {
    const bool acc = t.kind == TriadKind::Accelerometer;
    const Eigen::Vector3d offset = acc ? Eigen::Vector3d(0.1, 5e-4, 2e-6) : Eigen::Vector3d(3.0, 0.02, 1e-4);
    const Eigen::Vector3d sensitivity(1e-4, 5e-7, 5e-9);
    TriadDrift d;
    for (int n = 0; n < 3; ++n)
      for (int i = 0; i < 3; ++i) {
        d.offset_per_c(i, n) = scale * offset[n] * U(rng);
        d.sensitivity_per_c(i, n) = scale * sensitivity[n] * U(rng);
      }
    out.push_back(d);
  }
  return out;
}

SimulatedThermal simulate_thermal(const ThermalSimSpec& spec) {
  check_spec(spec);
  SimulatedThermal out;
  out.procedure = simulate_procedure(spec.unit);
  for (auto& s : out.procedure.recording.steps) s.temperature_c = spec.reference_c;
  std::mt19937_64 rng(spec.seed + 101);
  DriftingUnit unit{spec, {}, rng};
  for (const auto& t : spec.unit.triads) unit.C.push_back(detail::sensor_from_housing(t.misalignment_deg * kDeg));
  std::normal_distribution<double> N01(0.0, 1.0);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  out.chamber.source = "simulated thermal chamber";
  for (const auto& t : spec.unit.triads) out.chamber.triads.push_back(Triad{t.name, t.kind});
  for (double T : spec.chamber_c)
    for (int s = 0; s < spec.shots_per_temperature; ++s) {
      const Eigen::Quaterniond q(draw_vector<4>(N01, rng).normalized());
      Step step;
      step.rotation = StepKind::Static;
      step.group = fmt::format("T{:g}", T);
      step.index = s;
      step.temperature_c = T;
      step.readings = unit.read(q.toRotationMatrix(), spec.chamber_field_N_nT, T);
      out.chamber.steps.push_back(std::move(step));
    }
  out.chamber.sort_steps();
  std::string& csv = out.stations_csv;
  csv = "station,temperature_c";
  for (const auto& t : spec.unit.triads) csv += fmt::format(",{0}_x,{0}_y,{0}_z", t.name);
  csv += '\n';
  for (double T : spec.station_c)
    for (int s = 0; s < spec.stations_per_temperature; ++s) {
      const double A = 360 * U(rng), P = spec.station_pitch_deg * (2 * U(rng) - 1), R = 360 * U(rng) - 180;
      const auto readings = unit.read(detail::housing_from_nav(A * kDeg, P * kDeg, R * kDeg), spec.field_N_nT, T);
      csv += fmt::format("{},{:.2f}", out.stations.size(), T);
      for (const auto& m : readings) csv += fmt::format(",{:.6f},{:.6f},{:.6f}", m[0], m[1], m[2]);
      csv += '\n';
      out.stations.push_back({T, A, P, R});
    }
  out.truth_json = truth_json(spec, out);
  return out;
}

}  // namespace hddcal
