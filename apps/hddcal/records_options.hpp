// What `calibrate --records` stores a calibration with: the unit, the date (default today),
// the procedure's SHA-256.
#pragma once

#include <string>

#include "hddcal/records/calibration_records.hpp"

namespace hddcal::cli {

/// Where `calibrate --unit` stores without --records: this file in the working directory.
inline constexpr const char* kDefaultRecords = "hddcal.sqlite";

/// The request of --unit, the records' file, --date for `procedure` of SHA-256 `sha256`.
/// Throws ArgumentError for records or a date without a unit, or a request
/// StoreRequest::validate refuses.
StoreRequest store_request(const std::string& unit, const std::string& records, const std::string& date,
                           const std::string& procedure, const std::string& sha256);

}  // namespace hddcal::cli
