#include "hddcal/navigation/survey/survey_pipeline.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/navigation/survey/geomagnetic_model.hpp"
#include "navigation/thermal_input.hpp"

namespace hddcal {
namespace {

/// The interference estimate's prior on the local field: the reference given with its σ (or
/// the WMM2025's error model's); none without an explicit reference.
std::optional<ReferencePrior> reference_prior(const SurveyRunOptions& o) {
  const SurveyOptions& s = o.survey;
  if (!s.reference_field_nT || !s.reference_dip_deg) return std::nullopt;
  const double dip = deg2rad(*s.reference_dip_deg);
  const FieldElements model = wmm2025_uncertainty(*s.reference_field_nT * std::cos(dip));
  return ReferencePrior{*s.reference_field_nT, dip, o.reference_field_sigma_nT.value_or(model.total_nT),
                        deg2rad(o.reference_dip_sigma_deg.value_or(model.inclination_deg))};
}

/// Each row's readings compensated for its temperature (compensate_temperature).
std::vector<CompensatedReadings> compensated_rows(const SensorLog& log, const Calibration* cal) {
  std::vector<CompensatedReadings> out;
  out.reserve(log.rows.size());
  for (const auto& row : log.rows)
    out.push_back(detail::compensate_temperature_at(cal, log.triads, row.readings, row.temperature_c, log.source, row.line));
  return out;
}

/// Each row's readings in the housing frame (calibrated where a calibration is given).
std::vector<std::vector<Eigen::Vector3d>> housing_readings(const SensorLog& log, const std::vector<CompensatedReadings>& rows,
                                                           const Calibration* cal) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  out.reserve(rows.size());
  for (const auto& row : rows) {
    std::vector<Eigen::Vector3d> r;
    for (std::size_t k = 0; k < log.triads.size(); ++k)
      r.push_back(cal ? cal->triad(log.triads[k].name).to_housing(row.readings[k]) : row.readings[k]);
    out.push_back(std::move(r));
  }
  return out;
}

/// Each row's name for messages: its station, else its md, else its line.
std::vector<std::string> row_labels(const SensorLog& log) {
  std::size_t col = log.id_names.size();
  for (const char* name : {"md_m", "station"})
    for (std::size_t i = 0; i < log.id_names.size(); ++i)
      if (log.id_names[i] == name) col = i;
  std::vector<std::string> out;
  for (const auto& row : log.rows)
    out.push_back(col < log.id_names.size() ? row.ids[col] : "line " + std::to_string(row.line));
  return out;
}

/// The roll groups' pointing spread where the log has rotation and group columns.
std::vector<GroupSpread> roll_group_spread(const SensorLog& log, const Calibration* cal) {
  std::size_t rot = log.id_names.size(), grp = log.id_names.size();
  for (std::size_t i = 0; i < log.id_names.size(); ++i) {
    if (log.id_names[i] == "rotation") rot = i;
    if (log.id_names[i] == "group") grp = i;
  }
  if (rot == log.id_names.size() || grp == log.id_names.size()) return {};
  std::vector<std::vector<Eigen::Vector3d>> readings;
  std::vector<std::string> group;
  for (const auto& row : log.rows) {
    readings.push_back(row.readings);
    group.push_back(row.ids[rot] == "roll" ? row.ids[grp] : "");
  }
  return pointing_spread(log.triads, readings, group, cal);
}

/// The checks' σ: the references' (the ones given with the run; with an interference estimate
/// the local field it estimated, with its σ) and each station's own from the sensors' noise.
SurveyOptions with_check_sigmas(SurveyOptions s, const SurveyRunOptions& o, const InterferenceEstimate& e,
                                const std::vector<Triad>& triads, const std::optional<std::vector<double>>& noise) {
  if (!e.empty()) {
    s.reference_field_nT = e.field_nT;
    s.reference_dip_deg = rad2deg(e.dip_rad);
    for (const auto& t : e.terms) {
      if (t.kind == InterferenceTermKind::FieldTotal) s.reference_field_sigma_nT = t.sigma;
      if (t.kind == InterferenceTermKind::Dip) s.reference_dip_sigma_deg = t.sigma;
    }
  } else {
    if (o.reference_field_sigma_nT && o.survey.reference_field_nT) s.reference_field_sigma_nT = *o.reference_field_sigma_nT;
    if (o.reference_dip_sigma_deg && o.survey.reference_dip_deg) s.reference_dip_sigma_deg = *o.reference_dip_sigma_deg;
  }
  if (noise) {
    double acc = 0, mag_var = 0;
    int mags = 0;
    for (std::size_t k = 0; k < triads.size(); ++k) {
      if (triads[k].kind == TriadKind::Accelerometer) acc = (*noise)[k];
      else mag_var += (*noise)[k] * (*noise)[k], ++mags;
    }
    // |g| and |B| of the mean vector: one component's noise, the magnetometers averaged; the
    // dip from both, at the references' magnitudes.
    const double mag = mags ? std::sqrt(mag_var) / mags : 0.0;
    s.station_gravity_sigma_mg = acc;
    s.station_field_sigma_nT = mag;
    const double G = s.reference_gravity_mg.value_or(kTypicalGravity_mg);
    const double F = s.reference_field_nT.value_or(kTypicalEarthField_nT);
    s.station_dip_sigma_deg = rad2deg(std::hypot(acc / G, mag / F));
  }
  return s;
}

/// The likely causes of a field that is not the reference's, for the refusals' messages.
constexpr const char* kFieldCauses =
    "a wrong site (a longitude or latitude sign?) or date, readings in other units, a drill string's "
    "interference beyond what the run can estimate (the BHA?), or a field that moved since the reference was "
    "measured (a magnetic storm: a base station's record removes it)";

/// The run's estimated local field against the reference (its departure kept in `run`); refused
/// beyond k σ.
/// The departure is held against the reference's σ alone: the estimate's own is the smaller part
/// of the difference's (a posterior against its prior), so this never refuses early.
void check_field(SurveyRun& run, const std::optional<ReferencePrior>& prior, const SurveyRunOptions& o) {
  if (!prior) return;
  run.field_departure = FieldDeparture{run.interference.field_nT - prior->field_nT,
                                       rad2deg(run.interference.dip_rad - prior->dip_rad), prior->field_sigma_nT,
                                       rad2deg(prior->dip_sigma_rad)};
  if (o.field_check_sigmas <= 0) return;
  const FieldDeparture& d = *run.field_departure;
  if (!(d.z() > o.field_check_sigmas)) return;
  throw ReferenceMismatchError(fmt::format(
      "the run's own field ({:.0f} nT, dip {:.2f}°) is not the reference's ({:.0f} ± {:.0f} nT, dip {:.2f} ± {:.2f}°): "
      "{:.0f}σ off, beyond {:g}σ; {}",
      prior->field_nT + d.field_nT, rad2deg(prior->dip_rad) + d.dip_deg, prior->field_nT, d.field_sigma_nT,
      rad2deg(prior->dip_rad), d.dip_sigma_deg, d.z(), o.field_check_sigmas, kFieldCauses));
}

/// Refuses a run of which no station passes its checks against a reference given.
void check_some_pass(const SurveyRun& run, const SurveyRunOptions& o) {
  if (!o.survey.reference_field_nT || run.stations.size() < 3) return;
  if (std::any_of(run.stations.begin(), run.stations.end(), [](const SurveyRunStation& s) { return s.station.pass; }))
    return;
  std::vector<double> f;
  for (const auto& s : run.stations) f.push_back(s.station.field_nT);
  std::nth_element(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(f.size() / 2), f.end());
  throw ReferenceMismatchError(fmt::format("none of the {} stations passes its checks against the reference (median |B| "
                                           "{:.0f} nT against {:.0f} nT, limit {:.0f} nT): {}",
                                           run.stations.size(), f[f.size() / 2], *run.options.reference_field_nT,
                                           run.options.field_limit_nT(), kFieldCauses));
}

}  // namespace

void SurveyRunOptions::validate() const {
  survey.validate();
  for (const auto& s : {reference_field_sigma_nT, reference_dip_sigma_deg, declination_sigma_deg})
    if (s && (!(*s > 0) || !std::isfinite(*s))) throw ArgumentError("survey: a reference's σ must be > 0");
  for (double s : {acc_sigma_mg, mag_sigma_nT})
    if (!(s >= 0) || !std::isfinite(s)) throw ArgumentError("survey: a noise σ must be ≥ 0");
  if (declination_deg && !(std::abs(*declination_deg) <= 180))
    throw ArgumentError("survey: the declination must lie within ±180°");
  if (!(field_check_sigmas >= 0) || !std::isfinite(field_check_sigmas))
    throw ArgumentError("survey: the field check's k σ must be ≥ 0 (0: off)");
  interference.validate();
}

namespace {

/// The noise per triad: given, or the calibration's estimate; without either, none (no σ).
std::optional<std::vector<double>> noise_of(const SensorLog& log, const Calibration* cal, const SurveyRunOptions& options) {
  try {
    return survey_noise(log.triads, cal, options.acc_sigma_mg, options.mag_sigma_nT);
  } catch (const ArgumentError&) {
    if (options.acc_sigma_mg > 0 || options.mag_sigma_nT > 0) throw;
  }
  return std::nullopt;
}

/// What surveys each row with the run's estimate: the noise and the calibration's covariance
/// grown by the estimate's misfit (a Birge ratio: a calibration a little off grows the stations'
/// whole error budget; the corrected azimuths' 2σ coverage 83.5 → 91 % at k = 2σ off,
/// docs/results.md), the references and the correction.
struct RowSurveyor {
  const std::vector<Triad>& triads;
  const Calibration* cal;
  std::optional<std::vector<double>> noise;
  std::optional<Calibration> grown;
  SurveyOptions corrected;
  double dec_var = 0.0;

  RowSurveyor(const SensorLog& log, const Calibration* c, const SurveyRunOptions& options, const SurveyRun& run)
      : triads(log.triads), cal(c), noise(noise_of(log, c, options)) {
    if (!run.interference.empty()) {
      if (noise)
        for (std::size_t k = 0; k < noise->size(); ++k) (*noise)[k] *= run.interference.noise_scale[k];
      if (cal) {
        grown = *cal;
        for (std::size_t k = 0; k < triads.size(); ++k)
          for (auto& t : grown->triads)
            if (t.triad.name == triads[k].name && t.covariance) *t.covariance *= std::pow(run.interference.noise_scale[k], 2);
      }
    }
    corrected = run.options;
    corrected.interference_H = run.interference.correction();
    dec_var = std::pow(deg2rad(options.declination_sigma_deg.value_or(0.0)), 2);
  }

  SurveyRunStation operator()(const CompensatedReadings& row, const SurveyRun& run, const SurveyRunOptions& options) const {
    SurveyRunStation s;
    s.thermal = row.status;
    s.station = survey_station(triads, row.readings, cal, corrected);
    if (options.declination_deg)
      s.azimuth_true = wrap_2pi(s.station.orientation.azimuth + deg2rad(*options.declination_deg));
    if (!run.interference.empty()) s.uncorrected = survey_station(triads, row.readings, cal, run.options);
    if (noise) {
      s.sigma = survey_sigma(triads, row.readings, grown ? &*grown : cal, *noise, &run.interference, &row.covariance);
      if (options.declination_sigma_deg) s.sigma_azimuth_true = std::sqrt(s.sigma->covariance(0, 0) + dec_var);
    }
    return s;
  }
};

}  // namespace

SurveyRun survey_run(const SensorLog& log, const Calibration* cal, const SurveyRunOptions& options) {
  options.validate();
  SurveyRun run;
  const std::vector<CompensatedReadings> rows = compensated_rows(log, cal);
  const std::optional<std::vector<double>> noise = noise_of(log, cal, options);
  if (options.interference.mode != InterferenceMode::Off) {
    InterferenceOptions io = options.interference;
    // The noise the stations' σ use; the magnetometers' largest where they differ.
    for (std::size_t k = 0; noise && k < log.triads.size(); ++k) {
      if (log.triads[k].kind == TriadKind::Accelerometer && options.interference.acc_sigma_mg == 0)
        io.acc_sigma_mg = (*noise)[k];
      if (log.triads[k].kind == TriadKind::Magnetometer && options.interference.mag_sigma_nT == 0)
        io.mag_sigma_nT = std::max(io.mag_sigma_nT, (*noise)[k]);
    }
    if (cal && io.constant_field_covariance_H.empty())
      for (const auto& t : log.triads) {
        // The calibration's offset errors: a field constant over the run, C Σ_o Cᵀ in H.
        const TriadCalibration& c = cal->triad(t.name);
        Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
        if (c.covariance) D = c.correction_matrix() * c.covariance->bottomRightCorner<3, 3>() * c.correction_matrix().transpose();
        io.constant_field_covariance_H.push_back(t.kind == TriadKind::Magnetometer ? D : Eigen::Matrix3d::Zero());
      }
    const std::optional<ReferencePrior> prior = reference_prior(options);
    run.interference = estimate_interference(log.triads, housing_readings(log, rows, cal), prior, io, row_labels(log));
    check_field(run, prior, options);
  }
  std::optional<std::vector<double>> scaled = noise;
  if (scaled && !run.interference.empty())
    for (std::size_t k = 0; k < scaled->size(); ++k) (*scaled)[k] *= run.interference.noise_scale[k];
  run.options = with_check_sigmas(cal ? with_calibration_references(options.survey, *cal) : options.survey, options,
                                  run.interference, log.triads, scaled);
  const RowSurveyor survey_row(log, cal, options, run);
  run.stations.reserve(log.rows.size());
  for (const auto& row : rows) run.stations.push_back(survey_row(row, run, options));
  run.spread = roll_group_spread(log, cal);
  check_some_pass(run, options);
  return run;
}

void extend_survey_run(SurveyRun& run, const SensorLog& more, const Calibration* cal, const SurveyRunOptions& options) {
  options.validate();
  const RowSurveyor survey_row(more, cal, options, run);
  const std::vector<CompensatedReadings> rows = compensated_rows(more, cal);
  run.stations.reserve(run.stations.size() + rows.size());
  for (const auto& row : rows) run.stations.push_back(survey_row(row, run, options));
}

}  // namespace hddcal
