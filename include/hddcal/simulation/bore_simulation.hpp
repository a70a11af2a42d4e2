// A simulated HDD crossing: the designed bore (entry tangent, sag bend, level run, over bend,
// exit tangent to the surface), and the unit's survey stations along it with the truth. Like
// the procedure simulator it shares only the conventions (conventions.md) with the estimators:
// every pose is built from Eigen::AngleAxis.
#pragma once

#include "hddcal/core/base_station.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/bha.hpp"
#include "hddcal/simulation/simulation.hpp"

namespace hddcal {

/// The crossing's design and the survey's conditions. Lengths in m, angles in deg.
struct BoreSpec {
  double heading_deg = 90.0;     ///< magnetic azimuth of the crossing (clockwise from North)
  double declination_deg = 0.0;  ///< true = magnetic + declination
  double length_m = 1000.0;      ///< horizontal distance from the entry to the exit
  double depth_m = 15.0;         ///< true vertical depth of the level run below the entry
  double entry_deg = 12.0;       ///< the entry tangent's angle below the horizontal
  double exit_deg = 10.0;        ///< the exit tangent's angle above the horizontal
  double radius_m = 300.0;       ///< radius of the two bends
  double spacing_m = 9.6;        ///< station spacing along the bore (a drill-pipe joint)
  /// The Earth's field in N at the site (nT): [horizontal, 0, vertical] for magnetic North.
  Eigen::Vector3d field_N_nT{20000.0, 0.0, 44000.0};
  /// Each station's time: the first at start_utc_s (s since 1970), each next station_interval_s
  /// later, written as time_utc (0: no times). With `field_variation` (a base station's record,
  /// not owned) the field at each station changes by the record's change since
  /// `variation_epoch_utc_s` (true north, east, down; turned to magnetic north by declination_deg):
  /// field_N_nT is the field then (unset: at start_utc_s, the first station's time).
  double start_utc_s = 0.0, station_interval_s = 0.0;
  const BaseStationRecord* field_variation = nullptr;
  std::optional<double> variation_epoch_utc_s;
  std::uint64_t seed = 3;
  /// The drill string's interference (docs/model.md, "The drill string's interference"): the BHA's geometry with
  /// its pole strengths (nT·m², in the order of BhaGeometry::pole_names) and a constant
  /// cross-axial field per magnetometer (nT, housing y and z, in the unit's magnetometer
  /// order; missing ones are zero). Without a BHA the readings carry no interference.
  std::optional<BhaGeometry> bha;
  std::vector<double> poles_nT_m2;
  std::vector<Eigen::Vector2d> cross_axial_nT;
  /// The tool in the hole and the depth (0: none): the housing's sag δI = s sin I (s drawn
  /// N(0, tool_sag_deg) per bore), its tilt per station N(0, tool_misalignment_deg) high side
  /// and laterally; the md recorded md·(1 + md_stretch) + N(0, md_sigma_m). The unit reads at
  /// the housing's attitude (the truth's angles are the housing's), where the hole's design
  /// puts it (the truth's positions at the true md).
  double tool_sag_deg = 0.0, tool_misalignment_deg = 0.0, md_stretch = 0.0, md_sigma_m = 0.0;
  /// Throws ArgumentError for a design that cannot be drilled (a bend that does not fit the
  /// depth or the length, non-positive lengths, angles outside 0…60°), or a BHA with other than
  /// one strength per pole or strengths not finite.
  void validate() const;
};

/// One station of the truth: where the unit was and how it was turned.
struct BoreTruthStation {
  double md_m = 0.0;              ///< the true md
  double md_recorded_m = 0.0;     ///< as recorded (BoreSpec's md errors; else the true)
  double inclination_deg = 0.0;   ///< drilling inclination, 90° + pitch
  double azimuth_deg = 0.0;       ///< magnetic
  double azimuth_true_deg = 0.0;
  double pitch_deg = 0.0, roll_deg = 0.0;
  Eigen::Vector3d position_N = Eigen::Vector3d::Zero();  ///< north, east, TVD from the entry (m)
};

/// The interference the spec's BHA gives at magnetometer `name` (nT, housing frame): the
/// poles' axial field and its cross-axial field (`index`: its place among the magnetometers).
Eigen::Vector3d bore_interference_at(const BoreSpec& spec, const std::string& name, std::size_t index);

/// A local field drawn within a reference's 1σ (a model's error: the field at a site differs
/// from the model's by crustal anomalies): total field, dip and declination each offset by a
/// normal draw of its σ. Returns [horizontal, 0, vertical] (nT) in magnetic N and sets
/// `declination_deg` to the drawn declination.
Eigen::Vector3d draw_local_field(double field_nT, double dip_deg, double declination_deg, double field_sigma_nT,
                                 double dip_sigma_deg, double declination_sigma_deg, std::uint64_t seed,
                                 double* drawn_declination_deg);

struct SimulatedBore {
  /// Survey stations (formats.md, a survey recording): station, md_m, acc_*, magK_* per row,
  /// the raw readings of `unit` (its misalignments, offsets and per-station noise).
  std::string stations_csv;
  BoreTruthStation entry;                  ///< the tie-on: md 0 at the surface
  std::vector<BoreTruthStation> stations;  ///< the truth per station, in md order
  std::string truth_json;                  ///< {"format": "hddcal.bore-truth.v1", "tie_on", "stations", "cfg"}
};

/// The designed crossing's point at measured depth `md_m` (0 … its length along the bore):
/// inclination (rad) and position (north, east, TVD from the entry; m), exact on its arcs.
BoreTruthStation bore_design_at(const BoreSpec& spec, double md_m);
/// The crossing's measured length from the entry to the exit (m).
double bore_design_length(const BoreSpec& spec);

/// Stations every `spacing_m` from the first joint to the exit (the last at the exit itself),
/// each read by `unit` (SimulationSpec: triads, gravity, acc_noise_mg and mag_noise_nT per
/// station) at the design's inclination and heading and a random roll.
SimulatedBore simulate_bore(const SimulationSpec& unit, const BoreSpec& spec);

}  // namespace hddcal
