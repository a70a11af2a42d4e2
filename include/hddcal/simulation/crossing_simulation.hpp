// A simulated crossing surveyed with the errors a run has and pinned by surface coils
// (docs/model.md, "One trajectory from surveys and coil fixes"): the true bore of simulate_bore's design, its survey stations
// (md, inclination, true azimuth) off by a declination error, an uncorrected axial interference,
// an inclination bias, per-station noise and a depth scale error; coils on the ground beside the
// bore located by the tracker (locate_coil on the dipole field at the unit's two magnetometers,
// fix_uncertainty for its covariance) from the unit's true pose, the relative vector then turned
// to north with the station's surveyed (erroneous) orientation. With the truth, and the error
// model (OWSG table) those errors follow.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hddcal/core/error_model.hpp"
#include "hddcal/core/path_fix.hpp"
#include "hddcal/simulation/bore_simulation.hpp"

namespace hddcal {

struct CrossingSpec {
  /// The design (heading is magnetic, declination the site's true one), the field and seed;
  /// its BHA and unit triads are not used.
  BoreSpec bore;
  /// The survey's errors, 1σ of each draw. Systematic (one draw per crossing): the reference's
  /// declination error, the drill string's axial field left uncorrected, the inclination bias,
  /// the depth scale. Random (per station): azimuth and inclination noise.
  double declination_error_deg = 0.3;
  double axial_interference_nT = 150.0;
  double inclination_bias_deg = 0.1;
  double depth_scale = 5e-4;  ///< relative (500 ppm)
  double azimuth_noise_deg = 0.1;
  double inclination_noise_deg = 0.05;
  /// The tool in the hole (0: none): the housing's sag, δI = s sin I with s drawn N(0, σ) per
  /// crossing (ISCWSA SAG); its tilt per station, N(0, σ) high side and laterally; each
  /// station's md off by N(0, σ) (m). The survey takes the housing's attitude for the hole's;
  /// the coil is measured in the housing's frame, whose attitude is measured right: a fix is
  /// turned by the attitude's errors alone. In the model as SAG, XYMI/XYML (Align), DRFR (Depth).
  double tool_sag_deg = 0.0;
  double tool_misalignment_deg = 0.0;
  double md_sigma_m = 0.0;
  /// The coils: at the stations nearest every `coil_spacing_m` of md (true; 0: none) and at
  /// `coil_md_m`, each `coil_right_m` to the bore's right at `coil_tvd_m` (the ground: 0 below
  /// the entry), surveyed to `coil_sigma_m` per axis.
  double coil_spacing_m = 150.0;
  std::vector<double> coil_md_m;
  double coil_right_m = 3.0;
  double coil_tvd_m = 0.0;
  double coil_sigma_m = 0.02;
  /// The tracker: the coil's moment (vertical, A·m²) and the coil-field noise (nT), the
  /// magnetometers at ±0.5 m on the unit's axis.
  double moment_Am2 = 2000.0;
  double coil_noise_nT = 0.02;
  /// A fix that disagrees: the coil of fix `bad_fix` (0-based; −1: none) surveyed
  /// `bad_fix_east_m` east of where it lies (a misread stake), recorded in the truth.
  int bad_fix = -1;
  double bad_fix_east_m = 0.0;
  /// Throws ArgumentError for σ that are negative or not finite, a coil spacing below 0.
  void validate() const;
};

struct SimulatedCrossing {
  TieOn tie_on;                        ///< the entry: md 0 at (0, 0, 0), the design's direction
  std::vector<BoreStation> stations;   ///< as surveyed: measured md, inclination, true azimuth
  std::vector<Eigen::Vector3d> truth_N;  ///< per station where the unit truly was (N, E, TVD; m)
  std::vector<PathFix> fixes;          ///< the coils located
  std::vector<Eigen::Vector3d> fix_truth_N;  ///< per fix the unit's true position
  SiteReference reference;             ///< what the survey used (its declination off by the error)
  std::string stations_csv;            ///< md,inclination_deg,azimuth_true_deg
  std::string fixes_csv;               ///< FIXES.csv (fusion.md)
  std::string model_csv;               ///< the errors' model, OWSG layout
  std::string reference_json;          ///< the reference, as tests/data/iscwsa/*.reference.json
  std::string truth_json;              ///< {"format": "hddcal.crossing-truth.v1", ...}
};

SimulatedCrossing simulate_crossing(const CrossingSpec& spec);

}  // namespace hddcal
