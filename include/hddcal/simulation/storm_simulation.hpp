// A base station's record of a synthetic geomagnetic storm (docs/site-field.md), for
// procedures and jobs simulated under a field that varies (simulate --storm, the demo).
//
// The field at the station, true north, east, down (nT), about its baseline:
//   - the quiet day's variation (Sq): a bump about local noon in each component, of amplitude
//     `quiet_nT` (20–60 nT at mid-latitudes);
//   - the storm's sudden commencement at `onset_h`: a step of `commencement_nT` in the
//     horizontal field within minutes (10–50 nT), which the main phase then takes over;
//   - the main phase: the ring current's depression of the horizontal field to `dst_nT` over
//     `main_phase_h` hours (Dst: a moderate storm −50 to −100 nT, an intense one below −100 nT;
//     Gonzalez et al. 1994, J. Geophys. Res. 99(A4), 5771), recovering as exp(−t/τ) with
//     τ = `recovery_h` (7.7 h: Burton, McPherron & Russell 1975, J. Geophys. Res. 80(31), 4204);
//   - the disturbance on top (substorms, pulsations): a sum of 48 sinusoids of periods 5–120
//     min, random phases, of 1σ `disturbance_nT` in north (0.8 of it east, 0.5 down) while the
//     storm is on, its envelope following the main phase and the recovery (a twentieth of it
//     before the onset).
// Seeded: the same spec gives the same record.
#pragma once

#include <cstdint>
#include <string>

#include "hddcal/core/base_station.hpp"

namespace hddcal {

struct StormSpec {
  std::uint64_t seed = 1;
  double start_utc_s = 1414800000.0;  ///< the record's first sample (s since 1970; 2014-11-01T00:00Z)
  double hours = 48.0;                ///< its length (h)
  double interval_s = 60.0;           ///< its samples' spacing (s; a minute file)
  double onset_h = 12.0;              ///< the sudden commencement, after the start (h)
  double commencement_nT = 30.0;
  double dst_nT = -150.0;             ///< the main phase's depth (nT, ≤ 0)
  double main_phase_h = 6.0;
  double recovery_h = 7.7;
  double disturbance_nT = 40.0;       ///< 1σ of the disturbance in north while the storm is on
  double quiet_nT = 30.0;             ///< the quiet day's variation's amplitude
  /// The station: its place (geodetic deg, east +) sets local noon; its baseline field.
  double latitude_deg = 40.0, longitude_deg = -105.0;
  double baseline_north_nT = 20900.0, baseline_east_nT = 2000.0, baseline_down_nT = 47500.0;
  std::string code = "SYN";
  /// Throws ArgumentError for a length, interval or time not finite or out of range (1 s …
  /// 1 h; up to 31 days), a positive Dst, a place off the globe.
  void validate() const;
};

/// The record (a variation file: its F the vector's magnitude).
BaseStationRecord synthetic_storm(const StormSpec& spec);

}  // namespace hddcal
