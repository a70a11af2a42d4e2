// The paper's misalignment calibration (method "paper"): Zikmund & Včelák, criteria of
// eqs. (3) and (6) with the errata of conventions.md fixed, solved per triad with Ceres'
// Levenberg–Marquardt. See docs/model.md, "The paper's method", for each interpretation.
//
// It assumes what the paper assumes: the housing axis points exactly to magnetic West during
// the roll turn (zero x field), the turntable axis is vertical and the field is homogeneous
// and steady. Where these do not hold its angles are biased (about 0.1° per 100 nT of x field).
#pragma once

#include <vector>

#include "hddcal/calibration.hpp"
#include "hddcal/ml_calibrator.hpp"
#include "hddcal/recording.hpp"

namespace hddcal {

/// One row of the paper's Table 1: the misalignments Zikmund & Včelák measured on their unit.
struct PaperTableRow {
  const char* triad;                 ///< "acc", "mag1", "mag2"
  Eigen::Vector3d misalignment_deg;  ///< [γ azimuth, δ pitch, ε roll] (deg)
};
/// Zikmund & Včelák, Table 1 (acc, mag1, mag2).
const std::vector<PaperTableRow>& paper_table1();

struct PaperOptions {
  int max_iterations = 200;
  bool compute_covariance = true;
  CoverageOptions coverage;
};

Calibration calibrate_paper(const Recording& recording, const PaperOptions& options = {});

}  // namespace hddcal
