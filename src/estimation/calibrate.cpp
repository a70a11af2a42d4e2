#include "hddcal/estimation/calibrate.hpp"

#include <fmt/format.h>

#include <cmath>

#include <algorithm>
#include <map>
#include <vector>

#include "estimation/estimators.hpp"
#include "estimation/robust_fit.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "hddcal/estimation/step_prediction.hpp"
#include "hddcal/io/plausibility.hpp"

namespace hddcal {

namespace {

/// Throws InputError when most steps of one turn (a rotation, or a roll group) of at least
/// three steps lie beyond the rejection threshold of the sensor model (they are not outliers
/// then: the readings follow another model), naming the triad axis whose residuals are the
/// largest in its own noise: an axis in another unit.
void check_fit(const Calibration& cal, const Recording& rec) {
  std::map<std::pair<int, std::string>, std::pair<std::size_t, std::size_t>> turns;  // (steps, rejected)
  for (const auto& f : cal.step_fits) {
    const Step& st = rec.steps.at(f.step);
    if (st.rotation == StepKind::Static) continue;
    auto& [n, r] = turns[{static_cast<int>(st.rotation), st.group}];
    ++n, r += f.residual_sigma > detail::kRejectSigma;
  }
  std::size_t steps = 0, rejected = 0;
  for (const auto& [key, nr] : turns)
    if (nr.first >= 3 && 2 * nr.second > nr.first) steps = nr.first, rejected = nr.second;
  if (rejected == 0) return;
  std::string worst = "the readings";
  double worst_rms = 0.0;
  try {
    // The triad whose residuals are the largest in its own noise; in it the axis whose readings
    // barely change (a hundredth of the others': ×0.001) or else the one of the largest residual.
    const std::vector<StepPrediction> p = predict_steps(cal, rec);
    double worst_z = 0.0;
    std::size_t wk = 0;
    Eigen::Vector3d rms_k = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < cal.triads.size(); ++k) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      std::size_t n = 0;
      for (std::size_t i = 0; i < rec.steps.size(); ++i)
        if (!p[i].reading.empty()) sum += (rec.steps[i].readings[k] - p[i].reading[k]).cwiseAbs2(), ++n;
      const Eigen::Vector3d rms = (sum / static_cast<double>(std::max<std::size_t>(n, 1))).cwiseSqrt();
      const double z = rms.norm() / std::max(cal.triads[k].noise_sigma, 1e-12);
      if (z > worst_z) worst_z = z, wk = k, rms_k = rms;
    }
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (const auto& st : rec.steps) lo = lo.cwiseMin(st.readings[wk]), hi = hi.cwiseMax(st.readings[wk]);
    const Eigen::Vector3d range = hi - lo;
    Eigen::Index axis = 0;
    if (range.minCoeff(&axis) >= 0.01 * range.maxCoeff()) rms_k.maxCoeff(&axis);
    worst = cal.triads[wk].triad.name + "_" + kAxisNames[static_cast<std::size_t>(axis)];
    worst_rms = rms_k[axis];
  } catch (const ArgumentError&) {
    // no predictions for this calibration: the message names no axis
  }
  throw InputError(rec.source, 0, 0,
                   fmt::format("{}: {} of {} steps of a turn lie beyond {:g}σ of the sensor model{}: not outliers but "
                               "readings of another model; is an axis in another unit than the others?",
                               worst, rejected, steps, detail::kRejectSigma,
                               worst_rms > 0 ? fmt::format(" (residual {:.4g} rms on this axis)", worst_rms) : ""));
}

/// Throws InputError (the recording, naming the axis) for a calibration no sensor can have:
/// a sensitivity outside kMin…kMaxSensitivity, an offset beyond what a reading may be (the
/// readers' limits, io/plausibility.hpp). Such a result comes from a recording whose axes
/// are in different units, not from a sensor.
void check_physical(const Calibration& cal, const Recording& rec) {
  const ReadOptions limits;
  for (const auto& t : cal.triads) {
    const bool acc = t.triad.kind == TriadKind::Accelerometer;
    const double max_offset = acc ? limits.max_acc_reading_mg : limits.max_mag_reading_nT;
    if (t.nonlinearity)
      for (std::size_t q = 0; q < t.nonlinearity->coefficients.size(); ++q)
        if (!(std::abs(t.nonlinearity->coefficients[q]) <= kMaxNonlinearCoefficient))
          throw InputError(rec.source, 0, 0,
                           fmt::format("{}: the fitted non-linearity ({}) has a coefficient of {:.3g}, beyond {:g} of the "
                                       "field no sensor has: the recording does not support these terms (fewer of "
                                       "the non-linear terms, or more shots)",
                                       t.triad.name, to_string(t.nonlinearity->shape), t.nonlinearity->coefficients[q],
                                       kMaxNonlinearCoefficient));
    for (int a = 0; a < 3; ++a) {
      const std::string axis = t.triad.name + "_" + kAxisNames[static_cast<std::size_t>(a)];
      if (t.scalar_K) {
        const double k = (*t.scalar_K)(a, a);
        if (!(k >= kMinSensitivity && k <= kMaxSensitivity))
          throw InputError(rec.source, 0, 0,
                           fmt::format("{}: the calibration finds a sensitivity of {:.3g}, where a sensor's is {} to "
                                       "{}: is this axis in another unit than the others ({})?",
                                       axis, k, kMinSensitivity, kMaxSensitivity, t.triad.unit()));
      }
      if (!(std::abs(t.offset[a]) <= max_offset))
        throw InputError(rec.source, 0, 0,
                         fmt::format("{}: the calibration finds an offset of {:.4g} {}, beyond any reading ({:g}): is "
                                     "this axis in another unit than the others?",
                                     axis, t.offset[a], t.triad.unit(), max_offset));
    }
  }
}

}  // namespace

void CalibrationOptions::validate() const {
  if (method == Method::Ml) ml.validate();
  else paper.validate();
  thermal.validate();
  field.validate();
}

namespace {

/// One fit of `recording` by the chosen method, checked.
Calibration fit(const Recording& recording, const CalibrationOptions& options) {
  Calibration cal;
  switch (options.method) {
    case Method::Ml: cal = calibrate_ml(recording, options.ml); break;
    case Method::Paper: cal = calibrate_paper(recording, options.paper); break;
    default: throw ArgumentError("calibrate: unknown method");
  }
  check_physical(cal, recording);
  check_fit(cal, recording);
  return cal;
}

}  // namespace

Calibration calibrate(const Recording& recording, const CalibrationOptions& options) {
  options.validate();
  Calibration cal = fit(recording, options);
  if (options.field.base_station) {
    // The field's variation removed with the orientation the first fit reads at each step,
    // then the unit calibrated again on the corrected readings.
    FieldVariationSummary removed;
    const Recording corrected = remove_field_variation(recording, cal, options.field, &removed);
    cal = fit(corrected, options);
    cal.field_variation = removed;
  } else if (auto flag = field_varied_flag(recording, cal, options.field.alpha)) {
    cal.flags.push_back(std::move(*flag));
  }
  // The temperature the procedure was recorded at: where a calibration without thermal terms holds.
  double sum = 0.0;
  int n = 0;
  for (const auto& step : recording.steps)
    if (step.temperature_c) sum += *step.temperature_c, ++n;
  if (n > 0) cal.procedure_temperature_c = sum / n;
  return cal;
}

Calibration calibrate(const Recording& procedure, const Recording& thermal, const CalibrationOptions& options) {
  return calibrate_thermal(calibrate(procedure, options), procedure, thermal, options.thermal);
}

}  // namespace hddcal
