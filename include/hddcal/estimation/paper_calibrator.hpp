// The paper's misalignment calibration (method "paper"), its options (calibrate(),
// estimation/calibrate.hpp, is the one entry): Zikmund & Včelák, criteria of
// eqs. (3) and (6) with the errata of conventions.md fixed, solved per triad with Ceres'
// Levenberg–Marquardt. See docs/model.md, "The paper's method", for each interpretation.
//
// It assumes what the paper assumes: the housing axis points exactly to magnetic West during
// the roll turn (zero x field), the turntable axis is vertical and the field is homogeneous
// and steady. Where these do not hold its angles are biased (about 0.1° per 100 nT of x field).
#pragma once

#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/procedure/coverage.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal {

struct PaperOptions {
  /// Levenberg–Marquardt iterations at most, per triad.
  int max_iterations = 200;
  /// The covariance of each triad's angles and offset from its criteria's scatter.
  bool compute_covariance = true;
  CoverageOptions coverage;

  /// Throws ArgumentError naming the first option out of its range.
  void validate() const;
};

}  // namespace hddcal
