// What `calibrate --records` stores a calibration with: the unit, the date (default today),
// the procedure's SHA-256.
#pragma once

#include <string>

#include "hddcal/records/calibration_records.hpp"

namespace hddcal::cli {

/// The request of --unit, --records, --date for `procedure`. Throws ArgumentError for one
/// given without the other or a request StoreRequest::validate refuses.
StoreRequest store_request(const std::string& unit, const std::string& records, const std::string& date,
                           const std::string& procedure);

}  // namespace hddcal::cli
