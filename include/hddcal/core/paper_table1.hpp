// Reference values: the misalignments Zikmund & Včelák measured on their unit (the paper in
// Zikmund & Včelák, Table 1), for the simulator's "paper" preset and the report's comparison.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hddcal {

/// One row of the paper's Table 1: the misalignments Zikmund & Včelák measured on their unit.
struct PaperTableRow {
  const char* triad;                 ///< "acc", "mag1", "mag2"
  Eigen::Vector3d misalignment_deg;  ///< [γ azimuth, δ pitch, ε roll] (deg)
};
/// Zikmund & Včelák, Table 1 (acc, mag1, mag2).
const std::vector<PaperTableRow>& paper_table1();

}  // namespace hddcal
