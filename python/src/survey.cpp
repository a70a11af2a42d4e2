// Python bindings: survey stations and the run's interference estimate.
#include "convert.hpp"

namespace hddcal::python {

namespace {

// ---- survey and track results ---------------------------------------------------------------

/// The interference estimate as a dict: mode, terms (name, unit, value, sigma,

/// sigma_calibration, prior_sigma, determined, why), field_H_nT per magnetometer,

/// stations_rejected, notes.
py::dict interference_dict(const InterferenceEstimate& e) {
  py::dict d;
  d["mode"] = to_string(e.mode);
  py::list terms;
  for (const auto& t : e.terms) {
    py::dict x;
    x["name"] = t.name, x["unit"] = t.unit, x["value"] = t.value, x["sigma"] = t.sigma;
    x["sigma_calibration"] = t.sigma_calibration;
    x["prior_sigma"] = t.prior_sigma, x["determined"] = t.determined, x["why"] = t.why;
    x["kind"] = to_string(t.kind), x["triad"] = t.triad;
    std::vector<std::string> reasons;
    for (UndeterminedReason r : t.reasons) reasons.emplace_back(to_string(r));
    x["reasons"] = reasons;
    terms.append(x);
  }
  d["terms"] = terms;
  py::dict field;
  for (std::size_t k = 0; k < e.triads.size(); ++k)
    if (!e.field_map[k].isZero()) field[py::str(e.triads[k])] = to_array(std::vector<double>{e.field_at(k)[0], e.field_at(k)[1], e.field_at(k)[2]});
  d["field_H_nT"] = field;
  std::vector<std::string> rejected;
  for (const auto& st : e.stations)
    if (st.rejected) rejected.push_back(st.label);
  d["stations_rejected"] = rejected;
  d["notes"] = e.notes;
  return d;
}

/// The stations of survey(): rows of readings with each row's temperature (°C; unset: none).
SensorLog station_log(const std::vector<Triad>& triads, const std::vector<std::vector<Eigen::Vector3d>>& rows,
                      const std::vector<std::optional<double>>& temperature_c) {
  if (!temperature_c.empty() && temperature_c.size() != rows.size())
    throw ArgumentError("temperature_c: " + std::to_string(temperature_c.size()) + " values for " + std::to_string(rows.size()) + " stations");
  SensorLog log;
  log.source = "readings";
  log.triads = triads;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SensorLog::Row r;
    r.line = i + 1;
    r.readings = rows[i];
    if (!temperature_c.empty()) r.temperature_c = temperature_c[i];
    log.rows.push_back(std::move(r));
  }
  return log;
}

py::dict survey_rows(const SensorLog& log, const Calibration* cal, const SurveyRunOptions& o) {
  const std::size_t n = log.rows.size();
  SurveyRun run;
  {
    py::gil_scoped_release nogil;
    run = survey_run(log, cal, o);
  }
  std::vector<double> az, pitch, roll, inc, g, b, dip, dg, db, ddip, s_az, s_inc, s_tf, az_u;
  const std::size_t nm = run.stations.empty() ? 0 : run.stations.front().station.azimuth_per_mag.size();
  Array am({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(nm)});
  py::array_t<bool> pa(static_cast<py::ssize_t>(n));
  std::vector<std::string> thermal;
  for (std::size_t i = 0; i < run.stations.size(); ++i) {
    const SurveyStation& s = run.stations[i].station;
    az.push_back(rad2deg(s.orientation.azimuth));
    pitch.push_back(rad2deg(s.orientation.pitch));
    roll.push_back(rad2deg(s.orientation.roll));
    inc.push_back(rad2deg(s.orientation.inclination()));
    g.push_back(s.gravity_mg), b.push_back(s.field_nT), dip.push_back(rad2deg(s.dip));
    dg.push_back(s.gravity_error_mg.value_or(kNaN));
    db.push_back(s.field_error_nT.value_or(kNaN));
    ddip.push_back(s.dip_error_deg.value_or(kNaN));
    for (std::size_t k = 0; k < nm; ++k) am.mutable_data()[i * nm + k] = rad2deg(s.azimuth_per_mag[k]);
    pa.mutable_data()[i] = s.pass;
    const auto& sg = run.stations[i].sigma;
    s_az.push_back(sg ? rad2deg(sg->azimuth) : kNaN);
    s_inc.push_back(sg ? rad2deg(sg->inclination) : kNaN);
    s_tf.push_back(sg ? rad2deg(sg->toolface) : kNaN);
    const auto& u = run.stations[i].uncorrected;
    az_u.push_back(rad2deg(u ? u->orientation.azimuth : s.orientation.azimuth));
    thermal.push_back(to_string(run.stations[i].thermal));
  }
  // the columns of the survey CSV, by the same names (output/survey_report.hpp)
  using namespace survey_column;
  py::dict d;
  d[kAzimuth] = to_array(az), d[kPitch] = to_array(pitch), d[kRoll] = to_array(roll);
  d[kInclination] = to_array(inc);
  d[kGravity] = to_array(g), d[kField] = to_array(b), d[kDip] = to_array(dip);
  d[kSigmaAzimuth] = to_array(s_az), d[kSigmaInclination] = to_array(s_inc);
  d[kSigmaToolface] = to_array(s_tf);
  d["azimuth_per_mag_deg"] = am;  // the CSV's azimuth_<mag>_deg columns as one (n, magnetometers) array
  d[kGravityError] = to_array(dg), d[kFieldError] = to_array(db), d[kDipError] = to_array(ddip);
  d[kPass] = pa;
  d[kAzimuthUncorrected] = to_array(az_u);
  d[kThermal] = cal && cal->thermal ? py::object(py::cast(thermal)) : py::object(py::none());
  d["interference"] = run.interference.empty() ? py::object(py::none()) : py::object(interference_dict(run.interference));
  return d;
}

/// A BHA from a dict of the hddcal.bha.v1 layout or a path to one.
std::optional<BhaGeometry> bha_of(const py::object& bha) {
  if (bha.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(bha) || py::hasattr(bha, "__fspath__")) return read_bha(py::str(bha).cast<std::string>());
  py::dict d = bha.cast<py::dict>();
  if (!d.contains("format")) d["format"] = "hddcal.bha.v1";
  const std::string text = py::module_::import("json").attr("dumps")(d).cast<std::string>();
  return parse_bha(text, "bha");
}

/// survey (navigation).

}  // namespace

void bind_survey(py::module_& m) {
  m.def("survey", [](const py::object& readings, const py::object& calibration,
                     const std::optional<std::vector<std::string>>& triads, std::optional<double> reference_field_nT,
                     std::optional<double> reference_dip_deg, std::optional<double> reference_gravity_mg,
                     double acc_sigma_mg, double mag_sigma_nT, const std::string& interference, const py::object& bha,
                     std::optional<double> reference_field_sigma_nT, std::optional<double> reference_dip_sigma_deg,
                     const std::optional<std::vector<std::optional<double>>>& temperature_c) {
        const std::optional<Calibration> cal = optional_calibration(calibration);
        SurveyRunOptions o;
        o.survey.reference_field_nT = reference_field_nT, o.survey.reference_dip_deg = reference_dip_deg;
        o.survey.reference_gravity_mg = reference_gravity_mg;
        o.acc_sigma_mg = acc_sigma_mg, o.mag_sigma_nT = mag_sigma_nT;
        o.reference_field_sigma_nT = reference_field_sigma_nT, o.reference_dip_sigma_deg = reference_dip_sigma_deg;
        const auto mode = interference_mode_from_string(interference);
        if (!mode) throw ArgumentError("interference: auto, dual, msa or off");
        o.interference.mode = *mode;
        o.interference.bha = bha_of(bha);
        o.validate();
        const std::vector<std::optional<double>> temps = temperature_c.value_or(std::vector<std::optional<double>>{});
        if (py::isinstance<py::str>(readings) || py::hasattr(readings, "__fspath__")) {
          if (temperature_c) throw ArgumentError("temperature_c: a recording file carries its own temperature_c column");
          return survey_rows(read_sensor_log(path_of(readings)), cal ? &*cal : nullptr, o);
        }
        if (py::isinstance<Recording>(readings)) {
          const Recording& r = readings.cast<const Recording&>();
          std::vector<std::vector<Eigen::Vector3d>> rows;
          std::vector<std::optional<double>> own;
          for (const auto& s : r.steps) rows.push_back(s.readings), own.push_back(s.temperature_c);
          return survey_rows(station_log(r.triads, rows, temperature_c ? temps : own), cal ? &*cal : nullptr, o);
        }
        const Array a = readings.cast<Array>();
        const std::size_t k = triads_in(a);
        return survey_rows(station_log(triads_of(triads, cal ? &*cal : nullptr, k), rows_of_vectors(a, "readings", k), temps),
                           cal ? &*cal : nullptr, o); },
        py::arg("readings"), py::arg("calibration") = py::none(), py::kw_only(), py::arg("triads") = py::none(),
        py::arg("reference_field_nT") = py::none(), py::arg("reference_dip_deg") = py::none(),
        py::arg("reference_gravity_mg") = py::none(), py::arg("acc_sigma_mg") = 0.0, py::arg("mag_sigma_nT") = 0.0,
        py::arg("interference") = "off", py::arg("bha") = py::none(), py::arg("reference_field_sigma_nT") = py::none(),
        py::arg("reference_dip_sigma_deg") = py::none(), py::arg("temperature_c") = py::none(),
        R"doc(Surveys stations: orientation from corrected gravity and field, and the quality checks.

readings: a Recording, the path of a recording (CSV, its temperature_c column used), or an
array (n, triads, 3) of raw readings (mg, nT; sensor frame), accelerometer first.
calibration: a dict or a path; None uses the raw readings.
temperature_c: each station's temperature (°C; None for one without), for a calibration with
thermal terms (calibrate(thermal=...)): each reading is compensated at its temperature and
"thermal" says how ("compensated", "no_temperature": read at T_ref, "outside_range"); a
Recording's own temperature_c is used when not given.
References not given come from the calibration's estimated field and gravity.
Returns a dict of arrays: azimuth_deg (clockwise from magnetic North), pitch_deg (nose up),
roll_deg, inclination_deg (drilling: from the downward vertical, 90° + pitch), gtotal_mg,
btotal_nT, dip_deg, azimuth_per_mag_deg (n, magnetometers), the errors dg_mg, db_nT, ddip_deg
against the references (NaN without one), pass (the survey CSV's column names), and the 1σ sigma_azimuth_deg,
sigma_inclination_deg, sigma_toolface_deg: the readings' noise (acc_sigma_mg, mag_sigma_nT in
mg, nT; 0 = the calibration's estimate) and the calibration's covariance propagated (NaN
when no noise is known).
interference: "auto", "dual", "msa" or "off": the drill string's interference estimated from
all the stations at once (the magnetometers' difference, the reference's total field and dip
with their σ reference_field_sigma_nT, reference_dip_sigma_deg, default the WMM2025's error
model) and corrected; bha: its geometry (a dict or a path, hddcal.bha.v1). Then
azimuth_uncorrected_deg beside and "interference": its terms with σ, which the run determines
and why not, the stations rejected, notes.)doc");
}

}  // namespace hddcal::python
