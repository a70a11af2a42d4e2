// One entry to the calibration estimators: the method chosen by an option, the options of
// every method in one type validated in one place (the CLI and the Python module both call it).
#pragma once

#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/estimation/field_variation.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"
#include "hddcal/estimation/paper_calibrator.hpp"
#include "hddcal/estimation/thermal_calibrator.hpp"

namespace hddcal {

struct CalibrationOptions {
  Method method = Method::Ml;  ///< ml (the most accurate, the default) or the paper's criteria
  MlOptions ml;                ///< used by Method::Ml
  PaperOptions paper;          ///< used by Method::Paper
  ThermalOptions thermal;      ///< used with a thermal recording
  /// The field's variation during the procedure: a base station's record removes it (the
  /// recording fitted twice), else the fit is tested for it (flag field_varied).
  FieldVariationOptions field;

  /// Throws ArgumentError naming the first option out of its range (of the chosen method).
  void validate() const;
};

/// Calibrates `recording` with the chosen method. Throws ArgumentError (options),
/// ObservabilityError (what the recording cannot determine), SolverError.
Calibration calibrate(const Recording& recording, const CalibrationOptions& options = {});

/// Calibrates `procedure` as above, then its thermal terms from the chamber recording `thermal`
/// (calibrate_thermal, estimation/thermal_calibrator.hpp): the calibration at T_ref is the
/// procedure's, with each triad's drift beside it. Throws as above and as calibrate_thermal.
Calibration calibrate(const Recording& procedure, const Recording& thermal, const CalibrationOptions& options);

}  // namespace hddcal
