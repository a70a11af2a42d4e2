// The survey pipeline: a run of stations corrected with the calibration and, where asked, for
// the drill string's interference estimated from the whole run; each station's angles with
// their σ, the uncorrected angles beside them. One call for what `hddcal survey` and Python's
// `survey()` report.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "hddcal/core/calibration.hpp"
#include "hddcal/io/sensor_log.hpp"
#include "hddcal/navigation/survey/interference.hpp"
#include "hddcal/navigation/survey/survey.hpp"
#include "hddcal/navigation/survey/survey_uncertainty.hpp"

namespace hddcal {

struct SurveyRunOptions {
  /// References and limits of the quality checks. References not set are taken from the
  /// calibration's own estimate of the field and gravity (with_calibration_references); those
  /// serve the checks only, never the interference estimate's prior.
  SurveyOptions survey;
  /// 1σ of the reference's total field (nT) and dip (deg) for the interference estimate's
  /// prior: a model's error model (reference's "Btotal sigma (nT)", "Dip sigma (deg)"). Unset:
  /// the WMM2025's error model at the reference's horizontal field (Chulliat et al. 2025,
  /// table 3; navigation/geomagnetic_model.hpp), the reference taken as a model's value.
  std::optional<double> reference_field_sigma_nT, reference_dip_sigma_deg;
  /// 1σ of the declination (deg), where known: sigma_azimuth_true adds it.
  std::optional<double> declination_sigma_deg;
  /// The site's declination (deg, east +; true = magnetic + declination), where known: each
  /// station's azimuth_true is its corrected magnetic azimuth turned by it.
  std::optional<double> declination_deg;
  /// The interference estimate (mode Off: none). Its noise σ, where 0, is the one below.
  InterferenceOptions interference = [] {
    InterferenceOptions o;
    o.mode = InterferenceMode::Off;
    return o;
  }();
  /// Noise σ per reading (mg, nT) for the stations' σ; 0 = the calibration's estimate; without
  /// either the stations carry no σ (and the interference estimate estimates its own).
  double acc_sigma_mg = 0.0, mag_sigma_nT = 0.0;
  /// The run's own field against the reference (docs/model.md, "The run's field against the
  /// reference"): the interference estimate's local total field and dip may depart from the
  /// reference given by at most this many of the reference's σ; beyond, ReferenceMismatchError.
  /// 0: not checked (the field measured on site vouches for itself).
  double field_check_sigmas = 5.0;
  /// Throws ArgumentError for a reference, a limit, a σ or an interference option out of range.
  void validate() const;
};

struct SurveyRunStation {
  SurveyStation station;                 ///< corrected (calibration and interference)
  std::optional<SurveySigma> sigma;      ///< noise, calibration and interference estimate
  std::optional<double> sigma_azimuth_true;  ///< rad: sigma's azimuth with the declination's σ
  std::optional<double> azimuth_true;        ///< rad, in [0, 2π): the corrected azimuth + the declination
  std::optional<SurveyStation> uncorrected;  ///< without the interference correction (where made)
  /// How the row's temperature was used (None: the calibration has no thermal terms).
  ThermalStatus thermal = ThermalStatus::None;
};

/// The interference estimate's local field against the reference's (where both are).
struct FieldDeparture {
  double field_nT = 0.0, dip_deg = 0.0;        ///< estimate − reference
  double field_sigma_nT = 0.0, dip_sigma_deg = 0.0;  ///< the reference's σ the departure is held against
  double z() const { return std::max(std::abs(field_nT) / field_sigma_nT, std::abs(dip_deg) / dip_sigma_deg); }
};

struct SurveyRun {
  std::vector<SurveyRunStation> stations;  ///< one per row of the log
  std::optional<FieldDeparture> field_departure;  ///< with an interference estimate and a reference
  InterferenceEstimate interference;       ///< empty when none was made
  std::vector<GroupSpread> spread;         ///< roll groups' pointing spread (rotation/group columns)
  SurveyOptions options;                   ///< the references and limits used
};

/// Surveys every row of `log` with `calibration` (may be null: the raw readings are the housing
/// frame). Throws ArgumentError for options out of range or an interference mode the unit or
/// the reference cannot serve; ObservabilityError/SolverError from the interference estimate;
/// ReferenceMismatchError where the run's estimated field departs from the reference given
/// beyond `field_check_sigmas`, or where a reference is given and no station of three or more
/// passes its checks (the likely causes named).
SurveyRun survey_run(const SensorLog& log, const Calibration* calibration, const SurveyRunOptions& options);

/// `run` (survey_run's of a log with `options`) taken on to the rows of `more`, the log's next
/// rows (the same triads): each surveyed with the run's interference estimate, references and
/// checks' σ as they are (not estimated again; the roll groups' spread not taken on), appended
/// to run.stations. For a log that grows while it is drilled (job/live_job.hpp). Throws
/// ArgumentError as survey_run.
void extend_survey_run(SurveyRun& run, const SensorLog& more, const Calibration* calibration, const SurveyRunOptions& options);

}  // namespace hddcal
