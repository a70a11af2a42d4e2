// The bottom-hole assembly's geometry and its pole model of the drill string's axial
// interference (docs/model.md, "The drill string's interference").
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace hddcal {

/// Where the magnetometers and the steel ends sit on the housing axis (m, housing frame: +x
/// toward the bit). A steel end acts as a magnetic pole of strength p (nT·m², signed, constant
/// over a run) whose field at a magnetometer on the axis at x_k is p / (x_k − x_p)², pointing
/// away from the pole:
///
///   ΔB_k,x = p_behind / (x_k − x_behind)²  −  p_ahead / (x_ahead − x_k)²        (nT)
///
/// with x_behind < x_k < x_ahead. Either end may be absent (no steel there).
struct BhaGeometry {
  std::vector<std::string> magnetometers;  ///< triad names (mag1, mag2, ...)
  std::vector<double> positions_m;         ///< axial position of each, in that order (m)
  std::optional<double> steel_ahead_m;     ///< the steel ahead of the unit (motor, bit), m
  std::optional<double> steel_behind_m;    ///< the steel behind it (drill pipe), m

  /// Throws ArgumentError for no magnetometer, a name given twice, a position not finite or
  /// beyond 100 m, no steel end, or a magnetometer not strictly between the ends (within 1 cm
  /// of one, the pole model does not hold).
  void validate() const;
  /// The poles present, in order [behind, ahead]: their count (1 or 2).
  int num_poles() const;
  /// Names of the poles, in that order ("pole behind", "pole ahead").
  std::vector<std::string> pole_names() const;
  /// The axial field per unit pole strength at magnetometer `name` (1/m²), per pole in the
  /// order of num_poles: ΔB_x = coefficientsᵀ p. Throws ArgumentError for a name not listed.
  Eigen::VectorXd axial_coefficients(const std::string& name) const;
};

}  // namespace hddcal
