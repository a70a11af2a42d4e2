// Private: the report's thermal page data (output/report.cpp draws it with report.js).
#pragma once

#include <nlohmann/json.hpp>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"

namespace hddcal::detail {

/// Per triad of a calibration with a thermal record: the offset drift w_i(T) and the
/// sensitivity k_i(T) − 1 (ppm) of each axis over the covered range widened by a tenth on each
/// side, each with its 2σ band from the coefficients' full covariance (g Σ gᵀ, g_n = ΔTⁿ); and,
/// where the chamber recording is given, each shot's corrected magnitude minus the triad's
/// mean before and after the compensation, against its temperature. Null without a record.
nlohmann::ordered_json thermal_plot_json(const Calibration& cal, const Recording* chamber);

}  // namespace hddcal::detail
