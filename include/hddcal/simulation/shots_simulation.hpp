// Simulated reference shots (docs/site-field.md): a unit laid on a staked line at several spots,
// forward and back, under a field whose declination the simulation sets, with a spot over steel
// where asked. The simulator's own frames (simulation/sim_frames.hpp), no estimator's code.
#pragma once

#include "hddcal/core/base_station.hpp"

#include <optional>

#include <cstdint>
#include <string>

#include "hddcal/simulation/simulation.hpp"

namespace hddcal {

struct ReferenceShotsSpec {
  double line_azimuth_deg = 90.0;  ///< the line's true azimuth, forward (deg)
  double declination_deg = 0.0;    ///< the site's true declination (deg east)
  int spots = 5;                   ///< spots along the line
  int shots_per_direction = 2;     ///< forward and again back at each, rolls spread over the turn
  double housing_sigma_deg = 0.1;  ///< the housing laid on the line by eye, 1σ per shot (deg)
  int steel_spot = -1;             ///< a spot (0-based) over steel; −1: none
  double steel_nT = 400.0, steel_deg = 1.0;  ///< what the steel adds to |B| and turns the declination by
  /// Each shot's time: the first at start_utc_s (s since 1970), each next shot_interval_s later,
  /// written as time_utc (0: no times).
  double start_utc_s = 0.0, shot_interval_s = 0.0;
  /// With the times, the field varies as this base station's record does (not owned; true
  /// north, east, down), by its change since `variation_epoch_utc_s` (unset: start_utc_s): the
  /// unit's field is the field then. nullptr: constant.
  const BaseStationRecord* field_variation = nullptr;
  std::optional<double> variation_epoch_utc_s;
  std::uint64_t seed = 1;
};

struct SimulatedShots {
  std::string csv;  ///< station, direction, acc_*, magK_* (formats.md: a survey recording)
};

/// The shots of `unit` (its triads, noise, gravity and the magnitude and dip of field_W_nT: the
/// horizontal |(x, y)| and the vertical z) on the line of `spec`. Throws ArgumentError for no
/// spot or shot, or a count beyond the simulator's limit.
SimulatedShots simulate_reference_shots(const SimulationSpec& unit, const ReferenceShotsSpec& spec);

}  // namespace hddcal
