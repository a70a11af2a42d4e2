// Firmware export of a calibration: the corrections f_H = C_kᵀ (m_k − o_k) per triad.
#pragma once

#include <string>

#include "hddcal/core/calibration.hpp"

namespace hddcal {

/// Identity of a calibration, written into the export's comment.
struct ExportIdentity {
  std::string unit, date, source;
};

/// A C header (C99) a navigation firmware includes: per triad `HDDCAL_<NAME>_CT[3][3]`
/// (C_sensor_housingᵀ, row-major) and `HDDCAL_<NAME>_OFFSET[3]` (mg or nT), with the method,
/// unit, date and source in a comment.
std::string export_c_header(const Calibration& cal, const ExportIdentity& id);
/// The same matrices and offsets as plain JSON ("hddcal.correction.v1").
std::string export_json_matrices(const Calibration& cal, const ExportIdentity& id);

}  // namespace hddcal
