#include "hddcal/estimation/calibrate.hpp"

#include "hddcal/core/errors.hpp"

namespace hddcal {

void CalibrationOptions::validate() const {
  if (method == Method::Ml) ml.validate();
  else paper.validate();
}

Calibration calibrate(const Recording& recording, const CalibrationOptions& options) {
  options.validate();
  return options.method == Method::Ml ? calibrate_ml(recording, options.ml) : calibrate_paper(recording, options.paper);
}

}  // namespace hddcal
