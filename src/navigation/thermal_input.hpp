// Private to navigation/: an input's readings compensated for temperature, a temperature the
// calibration's model cannot take named at its row of the input (the survey's and the
// tracking pipeline's one way to say it).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/errors.hpp"

namespace hddcal::detail {

/// compensate_temperature (core/calibration.hpp) of the readings of line `line` of `source`
/// (°C; unset: none given), its ArgumentError thrown as InputError at that line.
inline CompensatedReadings compensate_temperature_at(const Calibration* calibration, const std::vector<Triad>& triads,
                                                     const std::vector<Eigen::Vector3d>& readings,
                                                     std::optional<double> temperature_c, const std::string& source,
                                                     std::size_t line) {
  try {
    return compensate_temperature(calibration, triads, readings, temperature_c);
  } catch (const ArgumentError& e) {
    throw InputError(source, line, 1, e.what());
  }
}

}  // namespace hddcal::detail
