#include "hddcal/job/job.hpp"

#include <sys/stat.h>


#include <fmt/format.h>

#include <GeographicLib/Geodesic.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <cmath>
#include <limits>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/statistics.hpp"
#include "hddcal/io/bha_json.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/io/calibration_json.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/procedure_reader.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"
#include "hddcal/navigation/survey/geomagnetic_model.hpp"
#include "hddcal/navigation/survey/reference_shots.hpp"
#include "hddcal/estimation/field_variation.hpp"
#include "hddcal/io/iaga2002.hpp"

namespace hddcal {
namespace {

/// The job's own file, for messages about its keys.
std::string job_file(const JobSpec& job) { return job.source.empty() ? "job" : job.source; }

/// The file the calibration came from: the procedure it was made from, or the one read.
const std::filesystem::path& calibration_source(const JobSpec& job) {
  return job.calibration.empty() ? job.procedure : job.calibration;
}

void check_stop(const JobOptions& o) {
  if (o.read.stop && o.read.stop->load()) throw Interrupted();
}

/// Step 1: the unit's calibration, made from its procedure (with its thermal recording) or read.
/// Whether every step of `procedure` has a time within `record` (the job's base station serves
/// the calibration too where it was recording then).
bool covers(const Recording& procedure, const BaseStationRecord& record) {
  if (record.time_s.empty()) return false;
  return std::all_of(procedure.steps.begin(), procedure.steps.end(), [&](const Step& s) {
    return s.time_utc_s && *s.time_utc_s >= record.time_s.front() && *s.time_utc_s <= record.time_s.back();
  });
}

void calibrate_unit(const JobSpec& job, const JobOptions& o, JobResult& r) {
  if (job.calibration.empty()) {
    r.procedure = read_procedure(job.procedure, o.read);
    // The calibration's solves poll the job's stop flag too (unless the caller gave its own).
    CalibrationOptions co = o.calibration;
    if (!co.ml.stop) co.ml.stop = o.read.stop;
    std::optional<BaseStationRecord> base;
    if (job.start_utc_s && std::any_of(r.procedure->steps.begin(), r.procedure->steps.end(),
                                       [](const Step& s) { return s.time_s.has_value(); }))
      set_start_utc(*r.procedure, *job.start_utc_s);
    if (!job.base_station.empty()) base = read_iaga2002_files(job.base_station);
    if (base && covers(*r.procedure, *base)) {
      co.field.base_station = &*base;
      r.log.push_back(fmt::format("calibration: the base station {}'s variation removed from the procedure", base->code));
    }
    if (job.thermal.empty()) {
      r.calibration = calibrate(*r.procedure, co);
    } else {
      const Recording chamber = read_procedure(job.thermal, o.read);
      r.calibration = calibrate(*r.procedure, chamber, co);
    }
    r.log.push_back(fmt::format("calibration: {} from {} ({} shots), noise {}", to_string(r.calibration.method),
                                job.procedure.filename().string(), r.procedure->steps.size(),
                                fmt::join([&] {
                                  std::vector<std::string> n;
                                  for (const auto& t : r.calibration.triads)
                                    n.push_back(fmt::format("{} {:.3g} {}", t.triad.name, t.noise_sigma, t.triad.unit()));
                                  return n;
                                }(), ", ")));
  } else {
    r.calibration = read_calibration(job.calibration);
    r.log.push_back(fmt::format("calibration: read from {}", job.calibration.filename().string()));
  }
}

/// The crustal field's change of declination along a bore from the spot of the reference shots
/// (1σ, rad): a point measurement near the entry keeps this of the declination's uncertainty
/// away from it. ISCWSA's IFR1 models keep 0.11° (DEC-U) of a surveyed local model; 0.1° here
/// for a bore of about a kilometre from its entry (docs/site-field.md).
constexpr double kCrustalDeclinationAlongBoreRad = 0.1 * kPi / 180.0;

/// Every row of `log` with a time_s and no time_utc gets start + time_s (JOB.json start_utc).
void place_in_utc(SensorLog& log, double start_utc_s) {
  for (auto& row : log.rows)
    if (row.time_s && !row.time_utc_s) row.time_utc_s = start_utc_s + *row.time_s;
}

/// A base station's record as the variation to remove, turned by the site's declination.
FieldVariationOptions base_station_options(const BaseStationRecord& b, const JobResult& r) {
  FieldVariationOptions fo;
  fo.base_station = &b;
  fo.declination_deg = rad2deg(wrap_pi(r.reference.declination_rad));
  return fo;
}

/// What the field's magnitude may move between reference shots and the stations drilled after
/// them where no base station measures it (nT, 1σ): a disturbed day's at mid-latitudes (Kp 4–5:
/// tens of nT over hours). A storm's main phase moves it by hundreds: the job is then refused,
/// naming a base station.
constexpr double kUnmeasuredVariationNT = 30.0;

/// Step 2's reference shots: the site's field, dip and declination from them (σ: the shots' and,
/// for the declination, the crustal change along the bore), its latitude and gravity kept.
void take_reference_shots(const JobSpec& job, const JobOptions& options, JobResult& r) {
  const JobReferenceShots& spec = *job.reference_shots;
  ReferenceShotsOptions o;
  o.line_azimuth_deg = spec.line_azimuth_deg, o.line_azimuth_sigma_deg = spec.line_azimuth_sigma_deg;
  SensorLog log = read_sensor_log(spec.shots, options.read);
  if (job.start_utc_s) place_in_utc(log, *job.start_utc_s);
  r.reference_epoch_utc_s = median_time_utc(log);
  // With a base station the shots too are taken to their median time: in a storm the field
  // moves tens of nT within the minutes the shots take.
  if (!job.base_station.empty() && r.reference_epoch_utc_s) {
    const BaseStationRecord b = read_iaga2002_files(job.base_station);
    log = remove_field_variation(log, r.calibration, base_station_options(b, r), *r.reference_epoch_utc_s);
  }
  const ReferenceShots shots = reference_from_shots(log, r.calibration, o);
  const SiteReference model = r.reference;
  r.reference.field_nT = shots.reference.field_nT, r.reference.field_sigma_nT = shots.reference.field_sigma_nT;
  r.reference.dip_rad = shots.reference.dip_rad, r.reference.dip_sigma_rad = shots.reference.dip_sigma_rad;
  if (job.base_station.empty()) {
    // Nothing measures how the field moves between the shots and the stations: its magnitude
    // and dip carry that too (kUnmeasuredVariationNT, a disturbed day's).
    r.reference.field_sigma_nT = std::hypot(r.reference.field_sigma_nT.value_or(0.0), kUnmeasuredVariationNT);
    r.reference.dip_sigma_rad = std::hypot(r.reference.dip_sigma_rad.value_or(0.0), kUnmeasuredVariationNT / r.reference.field_nT);
  }
  r.reference.declination_rad = shots.reference.declination_rad;
  r.reference.declination_sigma_rad = std::hypot(*shots.reference.declination_sigma_rad, kCrustalDeclinationAlongBoreRad);
  if (job.base_station.empty()) {
    // The declination moves with the field: across the horizontal field, the same 30 nT.
    const double horizontal_nT = std::max(1.0, r.reference.field_nT * std::cos(r.reference.dip_rad));
    r.reference.declination_sigma_rad = std::hypot(*r.reference.declination_sigma_rad, kUnmeasuredVariationNT / horizontal_nT);
  }
  r.log.push_back(fmt::format("reference shots: {} of {} spots agree; declination {:.3f}° ± {:.3f}° (the model's {:.3f}°), "
                              "with the crustal change along the bore ± {:.3f}°",
                              shots.used, shots.spots.size(), rad2deg(shots.reference.declination_rad),
                              rad2deg(*shots.reference.declination_sigma_rad), rad2deg(model.declination_rad),
                              rad2deg(*r.reference.declination_sigma_rad)));
  for (const auto& spot : shots.spots)
    if (!spot.used) r.log.push_back(fmt::format("reference shots: spot {} left out: {}", spot.name, spot.reason));
}

/// Step 2: the site's reference field.
void site_reference_of(const JobSpec& job, const JobOptions& options, JobResult& r) {
  if (!job.site) {
    r.reference = read_site_reference(job.reference);
    r.log.push_back(fmt::format("reference: read from {}", job.reference.filename().string()));
  } else {
    const GeomagneticModel& model = GeomagneticModel::wmm2025();
    const CalendarDate date = parse_iso_date(job.site->date);
    const double year = date.decimal_year();
    if (year < model.valid_from() || year > model.valid_to())
      throw InputError(job.source.empty() ? "job" : job.source, 0, 0,
                       fmt::format("site.date {} lies outside {}'s validity ({:g}–{:g})", job.site->date, model.name(),
                                   model.valid_from(), model.valid_to()));
    r.reference = site_reference(model, {job.site->latitude_deg, job.site->longitude_deg, job.site->height_m}, year);
    r.provenance = {model.name(), job.site->date, year, job.site->longitude_deg, job.site->height_m};
  }
  if (job.reference_shots) take_reference_shots(job, options, r);
  const SiteReference& f = r.reference;
  r.log.push_back(fmt::format("reference: |B| {:.1f} nT, dip {:.3f}°, declination {:.3f}° ± {:.3f}°", f.field_nT,
                              rad2deg(f.dip_rad), rad2deg(f.declination_rad),
                              rad2deg(f.declination_sigma_rad.value_or(0.0))));
}

/// The calibration is the unit's: it has every triad of `triads`, each of its kind.
void require_unit(const Calibration& cal, const std::filesystem::path& cal_file, const std::vector<Triad>& triads,
                  const std::filesystem::path& log_file) {
  for (const auto& t : triads) {
    const TriadCalibration* c = cal.find(t.name);
    if (!c || c->triad.kind != t.kind)
      throw InputError(cal_file.string(), 0, 0,
                       fmt::format("the calibration has no {} '{}', which {} has", t.unit(), t.name, log_file.string()));
  }
}

/// The rows from `from` on taken as stations for the path (those that pass their checks): each
/// row's md (its `md_m` column `c`), drilling inclination and true azimuth; the reasons of those
/// that fail.
std::vector<std::string> take_stations(const JobSpec& job, std::size_t c, std::size_t from, JobResult& r) {
  const SensorLog& log = r.stations_log;
  std::vector<std::string> failed;
  double previous_md = from > 0 ? r.row_md_m[from - 1] : -std::numeric_limits<double>::infinity();
  for (std::size_t i = from; i < log.rows.size(); ++i) {
    const SurveyRunStation& s = r.survey.stations[i];
    BoreStation b;
    b.md_text = log.rows[i].ids[c];
    b.md_m = std::strtod(b.md_text.c_str(), nullptr);
    b.inclination_rad = s.station.orientation.inclination();
    b.azimuth_rad = *s.azimuth_true;
    if (!(b.md_m > previous_md))
      throw InputError(job.stations.string(), log.rows[i].line, 0,
                       fmt::format("md {} does not increase (the row before has {})", b.md_text, log.rows[i - 1].ids[c]));
    previous_md = b.md_m;
    // A station that fails its checks (|g|, |B|, dip against the references) is not used: its
    // angles are not to be trusted, and the path runs on between its neighbours.
    if (!s.station.pass) {
      failed.push_back(fmt::format("md {} ({})", b.md_text, failed_checks(s.station, r.survey.options)));
      continue;
    }
    r.stations.push_back(b);
    r.station_rows.push_back(i);
  }
  for (std::size_t i = from; i < log.rows.size(); ++i) r.row_md_m.push_back(std::strtod(log.rows[i].ids[c].c_str(), nullptr));
  return failed;
}

/// Most stations failing is not a few bad stations: the references or the readings are wrong.
void require_most_pass(const JobSpec& job, const JobResult& r, const std::vector<std::string>& failed) {
  const std::size_t n = r.stations_log.rows.size(), pass = r.stations.size();
  if (2 * pass < n)
    throw InputError(job_file(job), 0, 0,
                     fmt::format("{}: only {} of the {} stations of {} pass their checks against the references ({}; "
                                 "first: {}): a wrong site or date, readings in other units, interference beyond "
                                 "what the run can estimate (interference \"{}\"; the BHA?), or a field that moved "
                                 "while drilling (a magnetic storm: a base station's record removes it)",
                                 job.site ? "site" : "reference", pass, n, job.stations.filename().string(),
                                 check_limits_text(r.survey.options),
                                 failed.empty() ? std::string("among the rows before") : failed.front(), job.interference));
}

/// Step 3's stations for the path; the job refused where fewer than half pass.
void path_stations(const JobSpec& job, std::size_t c, JobResult& r) {
  const SensorLog& log = r.stations_log;
  const std::vector<std::string> failed = take_stations(job, c, 0, r);
  require_most_pass(job, r, failed);
  const std::size_t n = log.rows.size(), pass = r.stations.size();
  r.log.push_back(fmt::format("survey: {} stations, md {}–{} m, {} pass the checks{}", n, log.rows.front().ids[c],
                              log.rows.back().ids[c], pass,
                              failed.empty() ? "" : fmt::format("; left out of the path: {}", fmt::join(failed, ", "))));
}

/// Step 3: every station surveyed, with the run's interference; the stations for the path.
/// The farthest a base station may lie from the site (km; docs/site-field.md).
constexpr double kMaxBaseStationKm = 500.0;
/// What a base station leaves of the variation at the site (docs/site-field.md): the variation
/// at two places differs by about d / kDecorrelationKm of itself (a regional disturbance's scale
/// at mid-latitudes; at the 500 km limit half of it), and the record's own resolution and the
/// turn into each housing leave a floor.
constexpr double kDecorrelationKm = 1000.0;
constexpr double kBaseStationFloorRad = 0.01 * kPi / 180.0;

/// A base station's variation removed from the stations (JOB.json base_station), counted from
/// the reference's epoch (the shots') or else the stations' median time.
void remove_base_station(const JobSpec& job, JobResult& r) {
  const BaseStationRecord b = read_iaga2002_files(job.base_station);
  double distance_km = kMaxBaseStationKm;  // a reference without a site: the limit's
  if (job.site) {
    // A base station far from the site sees another variation: a few nT per 100 km at mid-
    // latitudes on a quiet day, more in a storm; beyond kMaxBaseStationKm it is refused.
    double s12 = 0.0;
    GeographicLib::Geodesic::WGS84().Inverse(job.site->latitude_deg, job.site->longitude_deg, b.latitude_deg, b.longitude_deg, s12);
    if (s12 > kMaxBaseStationKm * 1000.0)
      throw InputError(job.base_station.front().string(), 0, 0,
                       fmt::format("the base station {} lies {:.0f} km from the site, beyond {:g} km: its variation is not "
                                   "the site's",
                                   b.code, s12 / 1000.0, kMaxBaseStationKm));
    r.log.push_back(fmt::format("base station {}: {:.0f} km from the site", b.code, s12 / 1000.0));
    distance_km = s12 / 1000.0;
  }
  const double epoch = r.reference_epoch_utc_s.value_or(median_time_utc(r.stations_log).value_or(0.0));
  r.base_station_epoch_utc_s = epoch;
  double range = 0.0;
  r.stations_log = remove_field_variation(r.stations_log, r.calibration, base_station_options(b, r), epoch, &range);
  r.base_station_range_nT = range;
  const double horizontal_nT = std::max(1.0, r.reference.field_nT * std::cos(r.reference.dip_rad));
  r.base_station_random_declination_rad = std::hypot(kBaseStationFloorRad, distance_km / kDecorrelationKm * range / horizontal_nT);
  r.log.push_back(fmt::format("base station {}: the field's variation since {} removed from the stations, up to {:.1f} nT; "
                              "the declination's random error it leaves ± {:.3f}° (DECR)",
                              b.code.empty() ? b.station : b.code, format_iso_utc(epoch), range,
                              rad2deg(*r.base_station_random_declination_rad)));
}

/// The stations' md_m column.
std::size_t md_column(const JobSpec& job, const SensorLog& log) {
  const auto md_col = std::find(log.id_names.begin(), log.id_names.end(), "md_m");
  if (md_col == log.id_names.end()) throw InputError(job.stations.string(), 1, 0, "the stations need an md_m column (m)");
  return static_cast<std::size_t>(md_col - log.id_names.begin());
}

/// How the stations are surveyed: the site's reference with its σ, the job's interference mode
/// and BHA (read into r.bha).
SurveyRunOptions survey_options_of(const JobSpec& job, const JobOptions& o, JobResult& r) {
  SurveyRunOptions so;
  so.survey.reference_field_nT = r.reference.field_nT;
  so.survey.reference_dip_deg = rad2deg(r.reference.dip_rad);
  if (r.reference.field_sigma_nT) so.reference_field_sigma_nT = *r.reference.field_sigma_nT;
  if (r.reference.dip_sigma_rad) so.reference_dip_sigma_deg = rad2deg(*r.reference.dip_sigma_rad);
  if (r.reference.declination_sigma_rad) so.declination_sigma_deg = rad2deg(*r.reference.declination_sigma_rad);
  so.declination_deg = rad2deg(r.reference.declination_rad);
  so.interference.mode = *interference_mode_from_string(job.interference);
  if (!job.bha.empty() && !r.bha) r.bha = read_bha(job.bha);
  so.interference.bha = r.bha;
  so.interference.stop = o.read.stop;
  return so;
}

void survey_stations(const JobSpec& job, const JobOptions& o, JobResult& r) {
  r.stations_log = read_sensor_log(job.stations, o.read);
  if (job.start_utc_s) place_in_utc(r.stations_log, *job.start_utc_s);
  if (!job.base_station.empty()) remove_base_station(job, r);
  const SensorLog& log = r.stations_log;
  require_unit(r.calibration, calibration_source(job), log.triads, job.stations);
  const std::size_t md_col = md_column(job, log);
  const SurveyRunOptions so = survey_options_of(job, o, r);
  try {
    r.survey = survey_run(log, &r.calibration, so);
  } catch (const ReferenceMismatchError& e) {
    // The field the run measured is not the site's: the site, its date or the reference given.
    throw InputError(job_file(job), 0, 0,
                     fmt::format("{}: the stations of {} do not fit this site's field: {}",
                                 job.site ? "site" : "reference", job.stations.filename().string(), e.what()));
  } catch (const InconsistentError& e) {
    // The run does not fit the calibration: most likely another unit's, named with the stations;
    // or, where the stations are timed and no base station is given, a field that varied while
    // they were drilled (a constant field is what the run's model holds).
    const bool timed = !log.rows.empty() && log.rows.front().time_utc_s.has_value();
    throw InputError(calibration_source(job).string(), 0, 0,
                     fmt::format("the stations of {} do not fit this unit's calibration: {}{}", job.stations.string(), e.what(),
                                 timed && job.base_station.empty()
                                     ? "; or the field varied while they were drilled (a magnetic storm): a base station's "
                                       "record (JOB.json base_station) removes it"
                                     : ""));
  }
  path_stations(job, md_col, r);
  if (!r.survey.interference.empty()) {
    std::vector<std::string> terms;
    for (const auto& t : r.survey.interference.terms)
      if (t.kind == InterferenceTermKind::AxialField)
        terms.push_back(fmt::format("{} {:.1f} ± {:.1f} nT", t.name, t.value, t.sigma));
    r.log.push_back(fmt::format("interference ({}): {}", to_string(r.survey.interference.mode), fmt::join(terms, ", ")));
  }
}

/// The tie-on leads to the first station as a drill string can: its md not beyond it (an md in
/// feet said so), its course bending no more than kMaxDoglegPer30mDeg (a magnetic azimuth given
/// as true named as such). Refused naming JOB.json's tie_on.
void check_tie_on(const JobSpec& job, const JobResult& r) {
  bool prepended = false;
  try {
    (void)stations_from_tie_on(r.stations, job.tie_on, "tie_on", prepended, r.reference.declination_rad);
  } catch (const ArgumentError& e) {
    throw InputError(job_file(job), 0, 0,
                     fmt::format("{} (the first station of {} passing its checks)", e.what(), job.stations.filename().string()));
  }
}

/// How near (m) an md read as feet must fall to a station to say so: a coil is logged at one.
constexpr double kFeetStationMatchM = 0.5;

/// "; in ft? …" where `md_m` read as feet falls on a station (within kFeetStationMatchM) and as
/// given lies beyond the survey, or where asked to say it regardless (`always`); "" otherwise.
std::string feet_hint(double md_m, const JobResult& r, bool always = false) {
  const double lo = r.job.tie_on.station.md_m - kMdRoundingM, hi = r.stations.back().md_m + kMdRoundingM;
  const double as_m = md_m * 0.3048;
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& s : r.stations) nearest = std::min(nearest, std::abs(s.md_m - as_m));
  const bool inside = md_m >= lo && md_m <= hi;
  if (nearest > kFeetStationMatchM || (inside && !always)) return {};
  return fmt::format("; in ft? {:g} ft is {:.2f} m, a station's md", md_m, as_m);
}

/// The station nearest `md_m` (the survey's index).
std::size_t station_at(const std::vector<BoreStation>& stations, double md_m) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < stations.size(); ++i)
    if (std::abs(stations[i].md_m - md_m) < std::abs(stations[best].md_m - md_m)) best = i;
  return best;
}

/// The coil's log agrees with its station: the unit stood there while it logged, so the ok
/// epochs' median inclination and azimuth are the station's within the options' bound.
void check_coil_station(const JobCoil& coil, const TrackRun& run, const JobResult& r, const JobOptions& o) {
  const std::size_t i = station_at(r.stations, coil.md_m);
  const SurveyRunStation& s = r.survey.stations[r.station_rows[i]];
  std::vector<double> daz, dinc;
  for (const auto& e : run.epochs) {
    daz.push_back(rad2deg(wrap_pi(e.fix.unit.azimuth - s.station.orientation.azimuth)));
    dinc.push_back(rad2deg(e.fix.unit.inclination() - s.station.orientation.inclination()));
  }
  if (daz.empty()) throw InputError(coil.log.string(), 0, 0, "no epoch");
  const double az = median(daz), inc = median(dinc);
  const double sa = s.sigma ? rad2deg(s.sigma->azimuth) : 0.0, si = s.sigma ? rad2deg(s.sigma->inclination) : 0.0;
  const double lim_az = std::max(o.station_match_deg, 5 * sa), lim_inc = std::max(o.station_match_deg, 5 * si);
  if (std::abs(az) > lim_az || std::abs(inc) > lim_inc)
    throw InputError(coil.log.string(), 0, 0,
                     fmt::format("the unit's orientation in this log is not that of the station at md {} (azimuth off by "
                                 "{:.2f}°, inclination by {:.2f}°; limits {:.2f}°, {:.2f}°): the log of another "
                                 "station, or the md is wrong{}",
                                 r.stations[i].md_text, az, inc, lim_az, lim_inc, feet_hint(coil.md_m, r, true)));
}

/// A window longer than any log (s): a log without an epoch column is one epoch.
constexpr double kWholeLog_s = 1e9;

/// Step 4: one coil located from its log, turned to true north, as a fix.
JobCoilOutcome locate_job_coil(const JobCoil& coil, const JobOptions& o, const JobResult& r) {
  const double dec = r.reference.declination_rad;
  TrackRunOptions to;
  // The tracker works in magnetic north: the moment turned from true by −declination.
  to.coil_moment_N = Eigen::AngleAxisd(-dec, Eigen::Vector3d::UnitZ()).toRotationMatrix() * coil.moment_N;
  to.earth_reference = r.survey.options;
  to.earth_reference.interference_H.clear();
  const std::vector<Eigen::Vector3d> correction = r.survey.interference.correction();
  for (std::size_t k = 0; k < r.stations_log.triads.size(); ++k)
    if (r.stations_log.triads[k].kind == TriadKind::Magnetometer && k < correction.size())
      to.interference_H.emplace_back(r.stations_log.triads[k].name, correction[k]);
  // The magnetometers' places on the axis: the BHA's where the job has one (the same unit).
  // By name: the coil log may list its magnetometers in another order than the stations.
  if (r.bha)
    for (std::size_t k = 0; k < r.bha->magnetometers.size(); ++k)
      to.mag_positions_by_name.emplace_back(r.bha->magnetometers[k], Eigen::Vector3d(r.bha->positions_m[k], 0.0, 0.0));
  if (coil.frequency_hz) to.demodulation.coil_frequency_hz = *coil.frequency_hz;
  // The unit stands still at its station for the whole log: without an epoch column the log is
  // one epoch.
  to.window_s = kWholeLog_s;
  JobCoilOutcome out;
  out.run = track_log(coil.log, &r.calibration, to, o.read);
  require_unit(r.calibration, calibration_source(r.job), out.run.triads, coil.log);
  // A coil logged beyond the survey (before the tie-on, after the last station) has no station
  // to be checked against or fused at: kept for the record, left out.
  const bool outside =
      coil.md_m < r.job.tie_on.station.md_m - kMdRoundingM || coil.md_m > r.stations.back().md_m + kMdRoundingM;
  if (!outside) check_coil_station(coil, out.run, r, o);
  StationFixOptions fo;
  fo.md_m = coil.md_m;
  fo.coil_N = coil.position_N;
  fo.coil_sigma_m = coil.position_sigma_m;
  fo.declination_rad = dec;
  fo.keep_poor = true;
  StationFixes f = station_fixes(out.run, fo);
  out.fix = f.fixes.front();
  out.fix->source = coil.log.string();
  out.left_out = f.reasons.front();
  if (outside)
    out.left_out = fmt::format("md {:g} m lies outside the survey (the tie-on at {:g} m, the last station at {} m): no "
                               "station to fuse it at",
                               coil.md_m, r.job.tie_on.station.md_m, r.stations.back().md_text);
  return out;
}

/// Step 5's model: the job's own (the unit's calibration, the run's interference, the
/// reference's declination σ in Rev5's terms), or the one given.
void tool_model_of(const JobSpec& job, const JobOptions& options, JobResult& r) {
  if (!job.model.empty()) {
    r.model = load_error_model(job.model);
    r.log.push_back(fmt::format("model: {} ({} terms)", job.model.filename().string(), r.model.terms.size()));
    return;
  }
  ToolModelOptions to;
  if (!r.survey.interference.empty()) to.axial_interference_nT = r.survey.interference.mean_axial_sigma_nT();
  to.declination_sigma_rad = r.reference.declination_sigma_rad;
  to.random_declination_sigma_rad = r.base_station_random_declination_rad;
  to.depth_reference_sigma_m = options.md_sigma_m;
  to.tool_tilt_sigma_rad = options.tool_tilt_deg * kPi / 180.0;
  ToolModel tm = tool_error_model(r.calibration, builtin_rev5_model(), to);
  r.model = std::move(tm.model);
  r.model_terms = std::move(tm.replaced);
  r.log.push_back(fmt::format("model: the unit's own ({} terms, {} set from this job)", r.model.terms.size(),
                              r.model_terms.size()));
}

/// The job's coil `i` located and taken among the fixes (or left out, with its reasons).
void locate_coil_i(const JobSpec& job, std::size_t i, const JobOptions& o, JobResult& r) {
  const JobCoil& coil = job.coils[i];
  check_stop(o);
  // An md beyond the survey that feet would put within it: the md's unit, not the coil's place.
  if (const std::string ft = feet_hint(coil.md_m, r); !ft.empty())
    throw InputError(job_file(job), 0, 0,
                     fmt::format("coils[{}].md_m: {:g} m lies beyond the survey (the last station at {} m){}: md_m is "
                                 "in metres",
                                 i, coil.md_m, r.stations.back().md_text, ft));
  JobCoilOutcome c = locate_job_coil(coil, o, r);
  if (c.left_out.empty()) {
    c.fusion_index = r.fixes.size();
    r.fixes.push_back(*c.fix);
    const PathFix& f = *c.fix;
    r.log.push_back(fmt::format("coil {}: at md {:.2f} m, range {:.2f} m, σ {:.3f} m", coil.log.filename().string(),
                                coil.md_m, f.rel_N.norm(), std::sqrt(f.rel_covariance_N.trace() / 3)));
  } else {
    r.log.push_back(fmt::format("coil {}: left out: {}", coil.log.filename().string(), c.left_out));
  }
  r.coils.push_back(std::move(c));
}

/// Counted once: the same log (the same file, through any path or link: the same device and
/// inode) is one measurement; coils from `from` on against every one before them.
void require_distinct_logs(const JobSpec& job, std::size_t from) {
  // Each log's key: its device and inode, or (a log that cannot be stat'ed) its path.
  std::map<std::string, std::size_t> seen;
  for (std::size_t a = 0; a < job.coils.size(); ++a) {
    struct stat st {};
    const std::string key = ::stat(job.coils[a].log.c_str(), &st) == 0
                                ? fmt::format("{}:{}", st.st_dev, st.st_ino)
                                : job.coils[a].log.lexically_normal().string();
    const auto [at, fresh] = seen.emplace(key, a);
    if (fresh || a < from) continue;
    throw InputError(job_file(job), 0, 0,
                     fmt::format("coils[{}].log: {} is coils[{}]'s log again: one measurement counted twice would "
                                 "be trusted twice",
                                 a, job.coils[a].log.filename().string(), at->second));
  }
}

void locate_coils(const JobSpec& job, const JobOptions& o, JobResult& r) {
  if (job.coils.empty()) {
    r.log.push_back("coils: none (the path is the survey's alone)");
    return;
  }
  require_distinct_logs(job, 0);
  for (std::size_t i = 0; i < job.coils.size(); ++i) locate_coil_i(job, i, o, r);
  if (!r.fixes.empty()) return;
  // Every coil left out: a systematic slip, not bad luck. Say which the numbers point to.
  std::string cause = "the coils' logs of other stations, or moments or positions mistyped";
  std::size_t fit = 0, epochs = 0;
  for (const auto& c : r.coils)
    for (const auto& e : c.run.epochs) {
      ++epochs;
      fit += e.quality.flags.has(FixFlag::PoorFit) ? 1 : 0;
    }
  if (epochs > 0 && 2 * fit >= epochs)
    cause = "the coils' moment_Am2 of the wrong sign (the moment while the current is positive, N, E, D) or the "
            "coils' md_m in other units: the dipole fits none of the epochs";
  throw InputError(job_file(job), 0, 0,
                   fmt::format("coils: every one of the {} coils is left out ({}): most likely {}", r.coils.size(),
                               r.coils.front().left_out, cause));
}

/// Every fix lies where the survey puts the unit, give or take its error: the coil's position
/// implied unit position (coil − relative vector) within kMaxFixOffset_m + 6σ (the survey's
/// largest axis at the nearest station) of the survey-only path; beyond, the coil's position is
/// in another frame or mistyped (kilometres off), and the job stops naming the coil.
constexpr double kMaxFixOffset_m = 20.0;
void check_fixes_near_path(const JobResult& r, const BorePath& survey_only) {
  for (std::size_t c = 0; c < r.coils.size(); ++c) {
    if (!r.coils[c].fusion_index) continue;  // left out already: not fused, not checked
    const PathFix& f = *r.coils[c].fix;
    const std::size_t i = station_at(r.stations, f.md_m);
    const Eigen::Vector3d unit = f.coil_N - f.rel_N;
    const double off = (unit - survey_only.survey.position_N[i]).norm();
    const double sigma = std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                                     survey_only.survey.covariance_N[i]).eigenvalues().maxCoeff()));
    if (off > kMaxFixOffset_m + 6 * sigma)
      throw InputError(r.job.source.empty() ? "job" : r.job.source, 0, 0,
                       fmt::format("coils[{}].position_m: the coil at ({:.2f}, {:.2f}, {:.2f}) m puts the unit {:.1f} m from where the "
                                   "survey has it at md {:.2f} m (its σ {:.2f} m): is position_m in the path frame "
                                   "(true north, east, TVD from the tie-on, m)?",
                                   c, f.coil_N.x(), f.coil_N.y(), f.coil_N.z(), off, f.md_m, sigma));
  }
}

/// The fixes' leave-one-out predictive deviance Σ rᵀC⁻¹r + ln det C over the fixes `kept` (a
/// cross-validated −2 log-likelihood up to a constant); +∞ where the fusion refuses.
double fix_deviance(const BorePath& path, const std::vector<bool>& kept) {
  double d = 0.0;
  for (std::size_t f = 0; f < kept.size(); ++f) {
    if (!kept[f]) continue;
    const FixResult& x = path.fused->fixes[f];
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(x.residual_covariance_N);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return std::numeric_limits<double>::infinity();
    d += x.residual_N.dot(ldlt.solve(x.residual_N)) + ldlt.vectorD().array().log().sum();
  }
  return d;
}

/// The terms that stand for how the path departs between the fixes from what the stations
/// say, sized by ISCWSA for any bore: the long-course-length terms (XCL) and the random
/// declination (DECR, DBHR: the field's change from station to station). Not the HDD terms the
/// job sizes itself (the md per station, the housing's tilt) nor the readings' noise twins.
bool between_fixes_term(const ErrorTerm& t) {
  return t.weighting == "XCL" || t.code == "DECR" || t.code == "DBHR";
}

/// The model with the terms `in` scaled by `s`.
template <class In>
ErrorModel scaled(ErrorModel model, In in, double s) {
  for (auto& t : model.terms)
    if (in(t)) t.magnitude *= s, t.magnitude_as_given *= s;
  return model;
}

/// The scale of the terms `in` among `scales` whose path predicts each fix best from the others
/// (the least leave-one-out deviance; 1, the model as it is, unless another is better): the
/// path, the model and its notes set to it.
template <class In>
void size_by_fixes(JobResult& r, const BorePathOptions& po, const std::vector<bool>& kept, In in,
                   const std::vector<double>& scales, const char* what) {
  const double as_is = fix_deviance(r.path, kept);
  double best_s = 1.0, best = as_is;
  std::optional<BorePath> best_path;
  for (double s : scales) {
    if (po.fusion.stop && po.fusion.stop->load()) throw Interrupted();
    try {
      BorePath p = compute_bore_path(r.stations, scaled(r.model, in, s), r.reference, po, r.plan, r.fixes);
      const double d = fix_deviance(p, kept);
      if (d < best) best = d, best_s = s, best_path = std::move(p);
    } catch (const InconsistentError&) {
      // narrower than the fixes allow: most of them disagree; not a candidate
    }
  }
  if (!best_path) return;
  for (const auto& t : r.model.terms)
    if (in(t))
      r.model_terms.push_back({t.code, t.magnitude_as_given, t.magnitude_as_given * best_s, t.unit,
                               fmt::format("scaled ×{:.3g} to what the coil fixes show between them", best_s)});
  r.model = scaled(r.model, in, best_s);
  r.model.info.name += fmt::format(", {} ×{:.3g} by the fixes", what, best_s);
  r.path = std::move(*best_path);
  r.log.push_back(fmt::format("model: the {} scaled ×{:.3g} (the fixes' leave-one-out deviance {:.1f}, as given {:.1f})",
                              what, best_s, best, as_is));
}

/// Step 5 with the job's own model: the path, the terms between the fixes sized by them.
/// ISCWSA's long-course-length and random declination terms (between_fixes_term) are sized for
/// any bore; the coil fixes measure the path between them: their scale among factors of 2 down
/// to kMinCourseScale, never wider than Rev5's. (The HDD terms, the md per station and the
/// housing's tilt, keep their priors: sized by the fixes too, the least deviance of a handful of
/// fixes chose them narrower than they were, 83–86 % along the hole held.) With fewer than
/// kMinFixesForCourseScale fixes used, the model as it is.
constexpr int kMinFixesForCourseScale = 3;
constexpr double kMinCourseScale = 1.0 / 64;
void fused_path_with_course_scale(JobResult& r, const BorePathOptions& po) {
  r.path = compute_bore_path(r.stations, r.model, r.reference, po, r.plan, r.fixes);
  if (!r.path.fused || r.path.fused->used < kMinFixesForCourseScale || !r.job.model.empty()) return;
  std::vector<bool> kept;
  for (const auto& f : r.path.fused->fixes) kept.push_back(f.used);
  std::vector<double> course;
  for (double s = 0.5; s >= kMinCourseScale * (1 - 1e-9); s *= 0.5) course.push_back(s);
  size_by_fixes(r, po, kept, between_fixes_term, course, "course and random declination terms");
}

/// Step 5's options: the model's, the tie-on, the fixes' test and the stop flag.
BorePathOptions path_options_of(const JobSpec& job, const JobOptions& options, const JobResult& r) {
  BorePathOptions po;
  po.uncertainty = options_for(r.model);
  po.uncertainty.per_source = false;  // OUT_DIR has no per-source table: 41 covariances per station saved
  po.tie_on = job.tie_on;
  po.fusion = options.fusion;
  if (!po.fusion.stop) po.fusion.stop = options.read.stop;  // a caller's own flag kept
  return po;
}

void log_path(JobResult& r) {
  const auto& p = r.path.position_N().back();
  const auto& s = r.path.survey.position_N.back();
  r.log.push_back(fmt::format("path: {} stations to md {}: north {:.2f} m, east {:.2f} m, tvd {:.2f} m{}",
                              r.stations.size(), r.stations.back().md_text, p.x(), p.y(), p.z(),
                              r.path.fused ? fmt::format(" (survey only {:.2f}, {:.2f}, {:.2f}); {} of {} fixes used",
                                                         s.x(), s.y(), s.z(), r.path.fused->used, r.fixes.size())
                                           : std::string()));
}

}  // namespace

void JobOptions::validate() const {
  calibration.validate();
  fusion.validate();
  read.validate();
  if (!(station_match_deg > 0 && station_match_deg <= 90))
    throw ArgumentError("job: the station match must lie in (0, 90]°");
  if (!(md_sigma_m >= 0 && md_sigma_m <= 10)) throw ArgumentError("job: the md's σ per station must lie in 0 … 10 m");
  if (!(tool_tilt_deg >= 0 && tool_tilt_deg <= 5)) throw ArgumentError("job: the tool's tilt σ must lie in 0 … 5°");
}

JobResult run_job(const JobSpec& job, const JobOptions& options) {
  options.validate();
  job.validate();
  JobResult r;
  r.job = job;
  calibrate_unit(job, options, r);
  check_stop(options);
  site_reference_of(job, options, r);
  survey_stations(job, options, r);
  check_tie_on(job, r);
  check_stop(options);
  locate_coils(job, options, r);
  tool_model_of(job, options, r);
  if (!job.plan.empty()) r.plan = read_bore_stations(job.plan, r.reference);
  const BorePathOptions po = path_options_of(job, options, r);
  check_fixes_near_path(r, compute_bore_path(r.stations, r.model, r.reference, po, r.plan));
  fused_path_with_course_scale(r, po);
  log_path(r);
  return r;
}

std::optional<JobResult> extend_job(const JobResult& base, const JobSpec& job, const JobOptions& options) {
  options.validate();
  job.validate();
  if (job.coils.size() < base.job.coils.size() || base.stations.empty()) return std::nullopt;
  SensorLog grown = read_sensor_log(job.stations, options.read);
  if (job.start_utc_s) place_in_utc(grown, *job.start_utc_s);
  const std::size_t from = base.stations_log.rows.size();
  if (grown.rows.size() < from || grown.triads.size() != base.stations_log.triads.size() ||
      grown.id_names != base.stations_log.id_names)
    return std::nullopt;
  // The rows the base surveyed, the same rows still (their readings, where no base station's
  // variation was taken from them).
  for (std::size_t k = 0; k < from; ++k) {
    const SensorLog::Row &a = grown.rows[k], &b = base.stations_log.rows[k];
    if (a.ids != b.ids || a.time_utc_s != b.time_utc_s || (job.base_station.empty() && a.readings != b.readings))
      return std::nullopt;
  }
  JobResult r = base;
  r.job = job;
  r.log.clear();
  SensorLog more = grown;
  more.rows.erase(more.rows.begin(), more.rows.begin() + static_cast<std::ptrdiff_t>(from));
  if (!job.base_station.empty() && !more.rows.empty()) {
    const BaseStationRecord b = read_iaga2002_files(job.base_station);
    double range = 0.0;
    more = remove_field_variation(more, r.calibration, base_station_options(b, r), *r.base_station_epoch_utc_s, &range);
    r.base_station_range_nT = std::max(r.base_station_range_nT.value_or(0.0), range);
  }
  check_stop(options);
  extend_survey_run(r.survey, more, &r.calibration, survey_options_of(job, options, r));
  r.stations_log.rows.insert(r.stations_log.rows.end(), more.rows.begin(), more.rows.end());
  const std::size_t c = md_column(job, r.stations_log), passed = r.stations.size();
  require_most_pass(job, r, take_stations(job, c, from, r));
  require_distinct_logs(job, base.job.coils.size());
  const std::size_t fixes = r.fixes.size();
  for (std::size_t i = base.job.coils.size(); i < job.coils.size(); ++i) locate_coil_i(job, i, options, r);
  const BorePathOptions po = path_options_of(job, options, r);
  try {
    // The path taken on from the conditioning's state at its last station (new fixes at the
    // end); fused again where it cannot be.
    std::optional<BorePath> path = extend_bore_path(base.path, r.stations, r.model, r.reference, po, r.fixes);
    r.path = path ? std::move(*path) : compute_bore_path(r.stations, r.model, r.reference, po, r.plan, r.fixes);
  } catch (const InconsistentError&) {
    // A new fix kilometres off is said as such, not as the fixes disagreeing.
    check_fixes_near_path(r, compute_bore_path(r.stations, r.model, r.reference, po, r.plan));
    throw;
  }
  if (r.fixes.size() > fixes) check_fixes_near_path(r, r.path);
  r.log.push_back(fmt::format("live: {} rows surveyed ({} stations for the path) and {} coils located with the "
                              "calibration, interference estimate and tool model held",
                              r.stations_log.rows.size() - from, r.stations.size() - passed,
                              job.coils.size() - base.job.coils.size()));
  log_path(r);
  return r;
}

}  // namespace hddcal
