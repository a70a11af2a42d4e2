// What the calibration records print and export (docs/records.md): the list, the comparison
// of consecutive calibrations (text and JSON), the records as CSV, a calibration's certificate.
#pragma once

#include <string>
#include <vector>

#include "hddcal/records/calibration_records.hpp"

namespace hddcal {

/// One line per record: id, unit, date, method, temperature, the procedure's hash (12 digits), flags.
std::string records_list_text(const std::vector<CalibrationRecord>& records);
/// Per pair its significant changes named ("mag1 pitch +0.31° ±0.02 (15σ): the unit changed"),
/// or that none is beyond the bound.
std::string records_diff_text(const std::string& unit, const std::vector<CalibrationPair>& pairs);
/// {"unit": SN, "pairs": [{"from": ID, "to": ID, "significant": [{"parameter", "change", "sigma",
/// "unit", "z"}], "z_bound": B}]}.
std::string records_diff_json(const std::string& unit, const std::vector<CalibrationPair>& pairs);
/// Every parameter of every record, one row each: record, unit, date, procedure_sha256,
/// temperature_c, method, flags, parameter, value, sigma, parameter_unit.
std::string records_to_csv(const std::vector<CalibrationRecords::History>& histories);
/// The certificate page of record `index` of a unit's history (its calibration as stored).
std::string certificate_html(const CalibrationRecords::History& history, std::size_t index, const Calibration& calibration,
                             const std::string& generated);

}  // namespace hddcal
