// Two bores that meet (docs/intersect.md, `simulate --intersect`): bore A drilled from the
// design's entry, bore B from its exit back towards it, their ends a gap apart; each surveyed
// with its own systematic errors and station noise, the declination's error shared (the site's
// reference); A's unit locating B's coil (at B's last station) from each of A's stations over its
// last metres, by the tracker (the coil's axis B's direction), turned with A's surveyed orientation. With the truth and the error
// model those errors follow (the declination a global term). Shares only the conventions with
// the estimators.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hddcal/core/error_model.hpp"
#include "hddcal/core/path_fix.hpp"
#include "hddcal/simulation/crossing_simulation.hpp"

namespace hddcal {

struct IntersectSimSpec {
  /// The design (its seed the draws'), the survey errors' σ (each bore its own draws but one
  /// declination error), the tracker's moment and coil-field noise; its coils are not used.
  CrossingSpec crossing;
  double meet_fraction = 0.5;  ///< where along the design's md the bores meet (0…1)
  double gap_m = 10.0;         ///< the ends' distance along the design (m)
  double ranging_m = 40.0;     ///< A's stations over its last this many metres each take a fix
  /// A fix that disagrees: fix `bad_fix` (0-based; −1: none) off by `bad_fix_m` east.
  int bad_fix = -1;
  double bad_fix_m = 0.0;
  /// Also the raw recordings the fixes come from: a random unit (misaligned up to 3°), its
  /// calibration procedure, and per ranging station a tracking log of B's coil (`raw_epochs`
  /// epochs, the unit at A's true pose, its md column A's surveyed md), from which `calibrate`
  /// and `track --ranging-out` make the ranging fixes. The fixes above are drawn as without.
  bool raw = false;
  int raw_epochs = 2;
  /// Throws ArgumentError for a meeting outside the design, a gap or ranging span not > 0.
  void validate() const;
};

struct SimulatedIntersect {
  std::vector<BoreStation> a, b;       ///< as surveyed (md, inclination, true azimuth)
  TieOn tie_on_a, tie_on_b;            ///< A's entry at (0, 0, 0); B's at the design's exit
  std::vector<RangingFix> fixes;
  std::vector<Eigen::Vector3d> a_truth_N, b_truth_N;  ///< where each station truly is (m)
  Eigen::Vector3d b_minus_a_true = Eigen::Vector3d::Zero();  ///< B's last station − A's, true (m)
  SiteReference reference;             ///< what the surveys used (its declination off by the error)
  std::string a_csv, b_csv;            ///< md,inclination_deg,azimuth_true_deg
  std::string ranging_csv, model_csv, reference_json, truth_json;
  /// With raw: the unit's procedure recording, and per ranging station its tracking log.
  std::string procedure_csv;
  std::vector<std::string> ranging_logs;
};

SimulatedIntersect simulate_intersect(const IntersectSimSpec& spec);

/// Its files by name: PREFIX.a.stations.csv, .b.stations.csv, .ranging.csv, .model.csv,
/// .reference.json, .truth.json; with raw also .unit.procedure.csv and .ranging-NN.tracklog.csv
/// (NN from 01, in the fixes' order).
std::vector<std::pair<std::string, std::string>> intersect_files(const SimulatedIntersect& x, const std::string& prefix);

}  // namespace hddcal
