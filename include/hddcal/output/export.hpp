// Firmware export of a calibration: per triad the correction f_H = M_k (m_k − o_k), with
// M_k = C_kᵀ K_k⁻¹ the calibration's correction matrix (TriadCalibration::correction_matrix;
// C_kᵀ alone where no scalar calibration K_k was estimated).
#pragma once

#include <string>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/error_model.hpp"

namespace hddcal {

/// Identity of a calibration, written into the export's comment.
struct ExportIdentity {
  std::string unit, date, source;
  /// Throws ArgumentError for a unit identity or date longer than 64 characters (a serial
  /// number is short text; the message shows 40 of them). Control characters and comment
  /// delimiters are taken out where the text is written into a comment.
  void validate() const;
};

/// A C header (C99) a navigation firmware includes: per triad `HDDCAL_<NAME>_CT[3][3]` (the
/// correction matrix M = Cᵀ K⁻¹, row-major; the name kept from when it was Cᵀ alone) and
/// `HDDCAL_<NAME>_OFFSET[3]` (mg or nT), with the method, unit, date and source in a comment.
/// Throws ArgumentError when a triad name is no C identifier, two names clash in upper case,
/// or a value is not finite; comment text is made safe (no "*/", no control characters).
std::string export_c_header(const Calibration& cal, const ExportIdentity& id);
/// The same matrices and offsets as plain JSON ("hddcal.correction.v1"): `CT` is M = Cᵀ K⁻¹.
std::string export_json_matrices(const Calibration& cal, const ExportIdentity& id);

/// Its header (`*.model-info.json`): the name, revision, tortuosity, and the identity.
std::string export_owsg_model_info(const ErrorModel& model, const ExportIdentity& id);

}  // namespace hddcal
