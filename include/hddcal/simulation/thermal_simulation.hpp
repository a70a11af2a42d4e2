// A unit whose triads drift with temperature (docs/model.md "Temperature"): its procedure
// at T_ref, a chamber recording at chosen temperatures (static shots at unknown orientations in
// a constant field) and survey stations at other temperatures, with the truth. Like the other
// simulators it shares only the conventions with the estimators: per axis
//   m_i = k_i(ΔT) (C f_H)_i + o_i + w_i(ΔT) + noise,  k = 1 + Σ κ_n ΔTⁿ,  w = Σ ω_n ΔTⁿ.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "hddcal/simulation/simulation.hpp"

namespace hddcal {

/// A triad's true drift: rows the axes x, y, z, column n − 1 the coefficient of ΔTⁿ.
struct TriadDrift {
  Eigen::Matrix3d offset_per_c = Eigen::Matrix3d::Zero();       ///< ω (mg or nT per °Cⁿ)
  Eigen::Matrix3d sensitivity_per_c = Eigen::Matrix3d::Zero();  ///< κ (per °Cⁿ)
};

/// Drifts drawn uniformly within ±`scale` × the spec's largest: offsets 3 nT/°C and
/// 0.1 mg/°C, curvature 0.02 nT/°C² and 5e-4 mg/°C², cubic 1e-4 nT/°C³ and 2e-6 mg/°C³;
/// sensitivities 100 ppm/°C, 0.5 ppm/°C², 0.005 ppm/°C³. scale 0: a unit that does not drift.
std::vector<TriadDrift> thermal_drift_preset(const SimulationSpec& unit, double scale, std::uint64_t seed);

struct ThermalSimSpec {
  SimulationSpec unit;              ///< triads, noise and the procedure (paper's, at reference_c)
  std::vector<TriadDrift> drift;    ///< per triad of unit; empty: none
  double reference_c = 25.0;        ///< the procedure's temperature (the drift's zero), °C
  std::vector<double> chamber_c{-10, 5, 20, 35, 50, 65, 80};  ///< the chamber's temperatures, °C
  int shots_per_temperature = 20;
  /// The chamber's constant field (nT, N): the unit's own field there, not the site's.
  Eigen::Vector3d chamber_field_N_nT{18000.0, 3000.0, 45000.0};
  std::vector<double> station_c{10, 25, 45, 75};  ///< the survey stations' temperatures, °C
  int stations_per_temperature = 25;
  Eigen::Vector3d field_N_nT{20000.0, 0.0, 44000.0};  ///< the site's field at the stations (nT)
  double station_pitch_deg = 15.0;  ///< stations' pitch uniform in ±this (any azimuth and roll)
  std::uint64_t seed = 1;
};

struct ThermalStationTruth {
  double temperature_c = 0.0;
  double azimuth_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
};

struct SimulatedThermal {
  Simulation procedure;  ///< at reference_c, temperature_c on every step
  Recording chamber;     ///< static shots, group "T<temperature>", temperature_c on every step
  std::string stations_csv;  ///< station, temperature_c, acc_*, magK_*
  std::vector<ThermalStationTruth> stations;
  std::string truth_json;    ///< hddcal.thermal-truth.v1: the drift, the stations, the unit
};

/// Throws ArgumentError for a spec out of range (temperatures, counts, drift per triad).
SimulatedThermal simulate_thermal(const ThermalSimSpec& spec);

}  // namespace hddcal
