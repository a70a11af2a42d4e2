// The calibration result as JSON (formats.md, "Calibration result"): writer and reader.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal {

/// The calibration result as JSON (format "hddcal.calibration.v1", formats.md) plus the
/// diagnostics an engineer needs to trust it.
std::string calibration_to_json(const Calibration& calibration, const Recording* recording = nullptr);
/// Parses a calibration JSON (the required keys of formats.md; extra keys are ignored).
Calibration calibration_from_json(std::string_view text, const std::string& source);
Calibration read_calibration(const std::filesystem::path& path);

}  // namespace hddcal
