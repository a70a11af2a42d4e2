#include "hddcal/navigation/tracking/tracking_pipeline.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/tracking_log.hpp"
#include "hddcal/navigation/tracking/epoch_fix.hpp"
#include "hddcal/navigation/survey/survey_uncertainty.hpp"
#include "navigation/thermal_input.hpp"

namespace hddcal {
namespace {

/// The moment of an epoch: the options', else the input's (`source`, `line`).
Eigen::Vector3d moment_of(const TrackRunOptions& o, const std::optional<Eigen::Vector3d>& from_input,
                          const std::string& source, std::size_t line) {
  if (o.coil_moment_N) return *o.coil_moment_N;
  if (from_input) return *from_input;
  throw InputError(source, line, 1, "no coil moment: give the coil moment or coil_m_n/e/d columns");
}

/// The value named `name` in a by-name list, or nullptr.
const Eigen::Vector3d* named(const std::vector<std::pair<std::string, Eigen::Vector3d>>& list, const std::string& name) {
  const auto it = std::find_if(list.begin(), list.end(), [&](const auto& f) { return f.first == name; });
  return it == list.end() ? nullptr : &it->second;
}

/// The interference correction of `o` in the order of `triads` (zero for the accelerometer);
/// empty without one.
std::vector<Eigen::Vector3d> interference_in_order(const std::vector<Triad>& triads, const TrackRunOptions& o) {
  if (o.interference_H.empty()) return {};
  std::vector<Eigen::Vector3d> out;
  for (const auto& t : triads) {
    if (t.kind != TriadKind::Magnetometer) {
      out.push_back(Eigen::Vector3d::Zero());
      continue;
    }
    const Eigen::Vector3d* c = named(o.interference_H, t.name);
    if (!c) throw ArgumentError(fmt::format("the interference estimate has no correction for magnetometer '{}'", t.name));
    out.push_back(*c);
  }
  return out;
}

/// `o`'s magnetometer positions by name in the order of `triads`' magnetometers (as given
/// without names).
std::vector<Eigen::Vector3d> positions_in_order(const std::vector<Triad>& triads, const TrackRunOptions& o) {
  if (o.mag_positions_by_name.empty()) return o.tracking.mag_positions_H;
  std::vector<Eigen::Vector3d> out;
  for (const auto& t : triads) {
    if (t.kind != TriadKind::Magnetometer) continue;
    const Eigen::Vector3d* p = named(o.mag_positions_by_name, t.name);
    if (!p) throw ArgumentError(fmt::format("no position for magnetometer '{}' (the BHA places its magnetometers by name)", t.name));
    out.push_back(*p);
  }
  return out;
}

/// Throws ArgumentError when the options or the calibration cannot serve these triads.
void check_triads(const std::vector<Triad>& triads, const Calibration* cal, const TrackRunOptions& o) {
  const std::size_t mags = triads.empty() ? 0 : triads.size() - 1;
  if (o.tracking.mag_positions_H.size() < mags)
    throw ArgumentError(fmt::format("{} magnetometers: give the magnetometer positions", mags));
  if (cal)
    for (const auto& t : triads)
      if (!cal->find(t.name)) throw ArgumentError("the calibration has no triad " + t.name + " of the tracking input");
}

bool has_reference(const SurveyOptions& s) {
  return s.reference_field_nT.has_value() || s.reference_dip_deg.has_value() || s.reference_gravity_mg.has_value();
}

/// The fix's assessment with the Earth-field QC of its epoch's half-sums against the
/// references (none without one).
/// `cal` is the unit's calibration, null when it has none (then `used` is the uncalibrated
/// unit's): such a fix is Uncalibrated; magnetometers that disagree are flagged either way.
FixAssessment assess(const std::vector<Triad>& triads, const std::vector<Eigen::Vector3d>& earth, const Calibration* cal,
                     const Calibration& used, const TrackRunOptions& o, const CoilFix& fix, const FixUncertainty* u,
                     const std::optional<FixInputSigma>& sigma) {
  FixAssessment a;
  SurveyOptions reference = o.earth_reference;  // checked after the run's interference correction
  reference.interference_H = o.tracking.interference_H;
  if (!has_reference(reference)) {
    a = assess_fix(fix, u, nullptr, reference);
  } else {
    const SurveyStation st = survey_station(triads, earth, cal, reference);
    a = assess_fix(fix, u, &st, reference);
  }
  if (!cal) a.flags.set(FixFlag::Uncalibrated);
  std::vector<Eigen::Vector3d> earth_H;
  double mag_noise = 0.0;
  for (std::size_t k = 0; k < triads.size(); ++k) {
    earth_H.push_back(used.triad(triads[k].name).to_housing(earth[k]) -
                      (o.tracking.interference_H.empty() ? Eigen::Vector3d::Zero() : o.tracking.interference_H[k]));
    if (sigma && triads[k].kind == TriadKind::Magnetometer) mag_noise = std::max(mag_noise, sigma->earth_noise[k]);
  }
  check_magnetometers_agree(a, triads, earth_H, mag_noise);
  return a;
}

/// The input σ of a recording's fixes; none when no Earth-field noise is known.
std::optional<FixInputSigma> input_sigma(const std::vector<Triad>& triads, const Calibration* cal,
                                         const TrackRunOptions& o) {
  FixInputSigma s;
  try {
    s.earth_noise = survey_noise(triads, cal, o.acc_sigma_mg, o.mag_sigma_nT);
  } catch (const ArgumentError&) {
    if (o.acc_sigma_mg > 0 || o.mag_sigma_nT > 0) throw;
    return std::nullopt;
  }
  s.coil_noise_nT = o.tracking.coil_noise_nT;
  s.moment_rel_sigma = o.moment_rel_sigma;
  s.mag_position_sigma_m = o.mag_position_sigma_m;
  return s;
}

/// An epoch's Earth-field and coil readings at T_ref: the half-sums compensated, each coil
/// field (a small change on the Earth's) divided by its magnetometer's k(ΔT) (and its
/// covariance with it); the thermal coefficients' covariance of the half-sums in `earth_cov`.
ThermalStatus compensate_epoch(const Calibration* cal, const std::vector<Triad>& triads, std::optional<double> temperature_c,
                               std::vector<Eigen::Vector3d>& earth, std::vector<Eigen::Vector3d>& coil,
                               Eigen::MatrixXd* coil_covariance, std::vector<Eigen::Matrix3d>& earth_cov,
                               const std::string& source, std::size_t line) {
  const CompensatedReadings c = detail::compensate_temperature_at(cal, triads, earth, temperature_c, source, line);
  if (c.status == ThermalStatus::None) return c.status;
  earth = c.readings;
  earth_cov = c.covariance;
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(3 * static_cast<Eigen::Index>(coil.size()));
  for (std::size_t k = 0, m = 0; k < triads.size(); ++k) {
    if (triads[k].kind != TriadKind::Magnetometer || m >= coil.size()) continue;
    coil[m] = coil[m].cwiseQuotient(c.sensitivity[k]);
    scale.segment<3>(3 * static_cast<Eigen::Index>(m)) = c.sensitivity[k].cwiseInverse();
    ++m;
  }
  if (coil_covariance && coil_covariance->rows() == scale.size())
    *coil_covariance = scale.asDiagonal() * *coil_covariance * scale.asDiagonal();
  return c.status;
}

}  // namespace

void TrackRunOptions::validate() const {
  tracking.validate();
  earth_reference.validate();
  if (coil_moment_N) check_coil_moment(*coil_moment_N, "the coil moment:");
  for (double s : {acc_sigma_mg, mag_sigma_nT, moment_rel_sigma, mag_position_sigma_m, window_s})
    if (!(s >= 0) || !std::isfinite(s)) throw ArgumentError("tracking: a σ or the window must be a finite number ≥ 0");
  demodulation.validate();
  for (const auto& [name, p] : mag_positions_by_name)
    if (!p.allFinite()) throw ArgumentError(fmt::format("tracking: magnetometer '{}''s position is not finite", name));
}

TrackRun track_recording(const SensorLog& log, const Calibration* cal, const TrackRunOptions& options) {
  options.validate();
  TrackRunOptions o = options;
  o.tracking.interference_H = interference_in_order(log.triads, options);
  o.tracking.mag_positions_H = positions_in_order(log.triads, options);
  if (log.coils.empty() || log.coils.size() != log.triads.size() - 1)
    throw InputError(log.source, 1, 1, "tracking needs acc, mag1…magN and as many coil1…coilN columns");
  check_triads(log.triads, cal, o);
  // Without a calibration the unit is located as it reads, with the σ of not knowing it.
  const Calibration uncalibrated = cal ? Calibration{} : uncalibrated_unit(log.triads);
  const Calibration& used = cal ? *cal : uncalibrated;
  const std::optional<FixInputSigma> sigma = input_sigma(log.triads, cal, o);
  TrackRun run{log.source, log.triads, false, {}};
  const auto epoch_col = static_cast<std::size_t>(std::find(log.id_names.begin(), log.id_names.end(), "epoch") -
                                                  log.id_names.begin());
  // md_m as the reader checked it: a number within 0–100 km
  const auto md_col = static_cast<std::size_t>(std::find(log.id_names.begin(), log.id_names.end(), "md_m") -
                                               log.id_names.begin());
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const auto& row = log.rows[i];
    TrackedEpoch e;
    e.epoch = epoch_col < row.ids.size() ? row.ids[epoch_col] : std::to_string(i);
    e.line = row.line;
    if (md_col < row.ids.size() && !row.ids[md_col].empty()) e.md_m = std::strtod(row.ids[md_col].c_str(), nullptr);
    const Eigen::Vector3d m = moment_of(o, row.coil_moment_N, log.source, row.line);
    std::vector<Eigen::Vector3d> earth = row.readings, coil = row.coil;
    std::optional<FixInputSigma> s = sigma;
    std::vector<Eigen::Matrix3d> earth_cov;
    e.thermal = compensate_epoch(cal, log.triads, row.temperature_c, earth, coil, nullptr, earth_cov, log.source, row.line);
    if (s) s->earth_covariance = earth_cov;
    e.fix = locate_coil(log.triads, earth, coil, m, &used, o.tracking);
    if (s) e.uncertainty = fix_uncertainty(log.triads, earth, coil, m, &used, o.tracking, *s, e.fix);
    e.quality = assess(log.triads, earth, cal, used, o, e.fix, e.uncertainty ? &*e.uncertainty : nullptr, s);
    if (o.raw_fixes && cal) e.raw = locate_coil(log.triads, row.readings, row.coil, m, nullptr, o.tracking);
    run.epochs.push_back(std::move(e));
  }
  return run;
}

TrackRun track_log(const std::filesystem::path& path, const Calibration* cal, const TrackRunOptions& options,
                   const ReadOptions& read) {
  options.validate();
  TrackRunOptions o = options;
  TrackRun run{path.string(), {}, true, {}};
  bool synchronous = false;
  Calibration uncalibrated;  // without a calibration: the uncalibrated unit's (track_recording)
  read_tracking_log(
      path, o.window_s,
      [&](const std::vector<Triad>& t, bool has_state) {
        run.triads = t, synchronous = has_state;
        o.tracking.mag_positions_H = positions_in_order(t, options);
        check_triads(t, cal, o);
        o.tracking.interference_H = interference_in_order(t, options);
        if (!cal) uncalibrated = uncalibrated_unit(t);
      },
      [&](const EpochSamples& s) {
        DemodulatedEpoch d = demodulate_epoch(run.triads, s, o.demodulation, run.source);
        const DemodulatedEpoch raw = d;
        const ThermalStatus thermal = compensate_epoch(cal, run.triads, s.temperature_c, d.earth, d.coil,
                                                       &d.coil_covariance, d.earth_covariance, run.source, s.first_line);
        const Eigen::Vector3d m = moment_of(o, s.moment_N, run.source, s.first_line);
        const Calibration& used = cal ? *cal : uncalibrated;
        const EpochFix f = locate_epoch(run.triads, d, m, &used, o.tracking, synchronous, o.moment_rel_sigma,
                                        o.mag_position_sigma_m);
        TrackedEpoch e;
        e.epoch = s.epoch, e.line = s.first_line, e.fix = f.fix, e.uncertainty = f.uncertainty, e.thermal = thermal;
        e.md_m = s.md_m;
        FixInputSigma noise;
        noise.earth_noise = d.earth_sigma;
        e.quality = assess(run.triads, d.earth, cal, used, o, f.fix, &f.uncertainty, noise);
        if (o.raw_fixes && cal) e.raw = fix_epoch(run.triads, raw, m, nullptr, o.tracking, synchronous);
        e.samples = d.samples_used, e.frequency_hz = d.frequency_hz;
        run.epochs.push_back(std::move(e));
      },
      read);
  return run;
}

void StationFixOptions::validate() const {
  if (md_m && (!std::isfinite(*md_m) || *md_m < 0)) throw ArgumentError("station fix: the md must be a finite number ≥ 0");
  if (!coil_N.allFinite()) throw ArgumentError("station fix: the coil's position must be finite");
  if (!(coil_sigma_m >= 0) || !std::isfinite(coil_sigma_m)) throw ArgumentError("station fix: the coil's σ must be ≥ 0");
  if (!std::isfinite(declination_rad)) throw ArgumentError("station fix: the declination must be finite");
}

namespace {

/// The md of every epoch of `run`: the options' where given (and then the epochs' must agree),
/// else each epoch's own.
/// How far a log's md and the md given may differ (m): the centimetre a crew writes md to.
constexpr double kMdAgreement_m = 0.01;

std::vector<double> epoch_mds(const TrackRun& run, const StationFixOptions& o) {
  std::vector<double> md;
  for (const auto& e : run.epochs) {
    if (e.md_m && o.md_m && std::abs(*e.md_m - *o.md_m) > kMdAgreement_m)
      throw InconsistentError(fmt::format("{}: epoch {} was recorded at md {:g} m, not at the md given ({:g} m; they must agree within 1 cm)",
                                          run.source, e.epoch, *e.md_m, *o.md_m));
    if (!e.md_m && !o.md_m) {
      const bool some = std::any_of(run.epochs.begin(), run.epochs.end(), [](const TrackedEpoch& x) { return x.md_m; });
      if (some) throw InconsistentError(fmt::format("{}: epoch {} has no md_m where others have one", run.source, e.epoch));
      throw ArgumentError("station fix: no md: the input has no md_m column and no md is given");
    }
    md.push_back(o.md_m ? *o.md_m : *e.md_m);
  }
  return md;
}

}  // namespace

StationFixes station_fixes(const TrackRun& run, const StationFixOptions& o) {
  o.validate();
  const std::vector<double> md = epoch_mds(run, o);
  std::vector<double> stations;  // distinct mds, in the order of their first epochs
  for (double m : md)
    if (std::find(stations.begin(), stations.end(), m) == stations.end()) stations.push_back(m);
  // Magnetic to true north: a vector at magnetic azimuth A lies at true azimuth A + D.
  const Eigen::Matrix3d T = Eigen::AngleAxisd(o.declination_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  StationFixes out;
  std::string why;
  for (double station : stations) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    Eigen::Vector3d poor_sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d poor_cov = Eigen::Matrix3d::Zero();
    int n = 0, of = 0;
    std::string first;
    for (std::size_t i = 0; i < run.epochs.size(); ++i) {
      if (md[i] != station) continue;
      const TrackedEpoch& e = run.epochs[i];
      ++of;
      if (!e.uncertainty)
        throw InconsistentError(fmt::format("{}: the fixes have no σ (give the noise, or a calibration that estimated it)",
                                            run.source));
      if (!e.quality.ok()) {
        if (first.empty()) first = fmt::format("epoch {}: {}", e.epoch, e.quality.detail());
        poor_sum += e.fix.position_N;
        poor_cov += e.uncertainty->covariance_N;
        continue;
      }
      sum += e.fix.position_N;
      cov += e.uncertainty->covariance_N;
      ++n;
    }
    std::string reason;
    if (n == 0) {
      out.left_out.push_back(fmt::format("md {:g} m: no epoch of {} is ok ({})", station, of, excerpt(first, 200)));
      if (why.empty()) why = first;
      if (!o.keep_poor) continue;
      sum = poor_sum, cov = poor_cov, n = of, reason = first;
    }
    PathFix f;
    f.md_m = station;
    f.md_text = fmt::format("{}", station);
    f.source = run.source;
    f.coil_N = o.coil_N;
    f.coil_sigma_m = o.coil_sigma_m;
    f.rel_N = T * (sum / n);
    f.rel_covariance_N = T * (cov / n) * T.transpose();
    out.fixes.push_back(std::move(f));
    out.reasons.push_back(std::move(reason));
  }
  if (out.left_out.size() == stations.size() && !o.keep_poor)
    throw InconsistentError(fmt::format("{}: no epoch of {} is ok, so the coil gives no fix ({})", run.source,
                                        run.epochs.size(), excerpt(why, 200)));
  return out;
}

std::vector<double> fix_errors(const TrackRun& run, const std::vector<Eigen::Vector3d>& truth_N) {
  if (truth_N.size() != run.epochs.size())
    throw ArgumentError(fmt::format("{} true positions for {} epochs", truth_N.size(), run.epochs.size()));
  std::vector<double> out;
  for (std::size_t i = 0; i < truth_N.size(); ++i) out.push_back((run.epochs[i].fix.position_N - truth_N[i]).norm());
  return out;
}

}  // namespace hddcal
