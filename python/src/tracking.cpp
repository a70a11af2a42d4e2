// Python bindings: the coil tracker: fixes from readings and from raw tracking logs.
#include "convert.hpp"

namespace hddcal::python {

namespace {

/// A tracking run as the dict of track() and track_log().
py::dict tracking_dict(const TrackRun& run) {
  std::vector<std::string> epochs, quality;
  std::vector<std::vector<std::string>> reasons;
  std::vector<Eigen::Vector3d> pos, sig;
  std::vector<Eigen::Matrix3d> cov;
  std::vector<double> range, residual, az, pitch, roll, major, minor, ell, snr, freq, samples;
  const Eigen::Vector3d nan3 = Eigen::Vector3d::Constant(kNaN);
  for (const auto& e : run.epochs) {
    const CoilFix& f = e.fix;
    epochs.push_back(e.epoch), quality.push_back(e.quality.reasons());
    reasons.emplace_back();
    for (FixFlag f : e.quality.flags.list()) reasons.back().emplace_back(to_string(f));
    pos.push_back(f.position_N), range.push_back(f.range_m), residual.push_back(f.residual_nT);
    az.push_back(rad2deg(f.unit.azimuth)), pitch.push_back(rad2deg(f.unit.pitch)), roll.push_back(rad2deg(f.unit.roll));
    const auto& u = e.uncertainty;
    cov.push_back(u ? u->covariance_N : Eigen::Matrix3d::Constant(kNaN));
    sig.push_back(u ? u->sigma_N : nan3);
    major.push_back(u ? u->ellipse_major_m : kNaN), minor.push_back(u ? u->ellipse_minor_m : kNaN);
    ell.push_back(u ? u->ellipse_azimuth_deg : kNaN), snr.push_back(u ? u->snr : kNaN);
    freq.push_back(e.frequency_hz), samples.push_back(static_cast<double>(e.samples));
  }
  using namespace tracking_column;  // the CSV's column names (output/tracking_report.hpp)
  py::dict d;
  d[kEpoch] = epochs, d["position_N"] = to_array(pos), d["covariance_N"] = to_array(cov), d["sigma_N"] = to_array(sig);
  d[kRange] = to_array(range), d[kResidual] = to_array(residual);
  d[kAzimuth] = to_array(az), d[kPitch] = to_array(pitch), d[kRoll] = to_array(roll);
  d[kEllipseMajor] = to_array(major), d[kEllipseMinor] = to_array(minor), d[kEllipseAzimuth] = to_array(ell);
  d[kSnr] = to_array(snr), d[kQuality] = quality, d["reasons"] = reasons;
  std::vector<std::string> thermal;
  for (const auto& e : run.epochs) thermal.push_back(to_string(e.thermal));
  const bool any = !run.epochs.empty() && run.epochs.front().thermal != ThermalStatus::None;
  d[kThermal] = any ? py::object(py::cast(thermal)) : py::object(py::none());
  if (run.from_log) d[kFrequency] = to_array(freq), d[kSamples] = to_array(samples);
  return d;
}

/// track, read_log, dipole_field (navigation).
void bind_track(py::module_& m) {
  m.def("track", [](const Array& earth, const Array& coil, const Array& moment_N, const py::object& calibration,
                    const std::optional<std::vector<std::string>>& triads, const std::optional<Array>& mag_positions_H,
                    const std::optional<Array>& initial_N, double coil_noise_nT, double acc_sigma_mg,
                    double mag_sigma_nT, double coil_moment_sigma, double mag_position_sigma_m,
                    const std::optional<std::vector<std::optional<double>>>& temperature_c) {
        const std::optional<Calibration> cal = optional_calibration(calibration);
        const std::size_t k = triads_in(earth);
        SensorLog log;
        log.source = "readings";
        log.triads = triads_of(triads, cal ? &*cal : nullptr, k);
        for (std::size_t j = 1; j < k; ++j) log.coils.push_back("coil" + std::to_string(j));
        const auto e = rows_of_vectors(earth, "earth", k);
        const auto c = rows_of_vectors(coil, "coil", k - 1);
        if (c.size() != e.size()) throw ArgumentError("coil: one row per epoch of earth expected");
        const auto m = vectors_of(moment_N, "moment_N", e.size());
        if (temperature_c && temperature_c->size() != e.size())
          throw ArgumentError("temperature_c: one value (or None) per epoch of earth expected");
        for (std::size_t i = 0; i < e.size(); ++i) {
          SensorLog::Row r;
          r.line = i + 1, r.readings = e[i], r.coil = c[i], r.coil_moment_N = m[i];
          if (temperature_c) r.temperature_c = (*temperature_c)[i];
          log.rows.push_back(std::move(r));
        }
        TrackRunOptions o;
        o.tracking.coil_noise_nT = coil_noise_nT;
        if (mag_positions_H) o.tracking.mag_positions_H = vectors_of(*mag_positions_H, "mag_positions_H", k - 1);
        if (initial_N) o.tracking.initial_N = vectors_of(*initial_N, "initial_N", 1).front();
        o.acc_sigma_mg = acc_sigma_mg, o.mag_sigma_nT = mag_sigma_nT;
        o.moment_rel_sigma = coil_moment_sigma, o.mag_position_sigma_m = mag_position_sigma_m;
        TrackRun run;
        {
          py::gil_scoped_release nogil;
          run = track_recording(log, cal ? &*cal : nullptr, o);
        }
        return tracking_dict(run); },
        py::arg("earth"), py::arg("coil"), py::arg("moment_N"), py::arg("calibration") = py::none(), py::kw_only(),
        py::arg("triads") = py::none(), py::arg("mag_positions_H") = py::none(), py::arg("initial_N") = py::none(),
        py::arg("coil_noise_nT") = TrackingOptions{}.coil_noise_nT, py::arg("acc_sigma_mg") = 0.0,
        py::arg("mag_sigma_nT") = 0.0, py::arg("coil_moment_sigma") = 0.0, py::arg("mag_position_sigma_m") = 0.0,
        py::arg("temperature_c") = py::none(),
        R"doc(Locates the excitation coil for each epoch (the pipeline `track` runs).

earth: array (n, triads, 3) of raw half-sum readings (mg, nT), accelerometer first.
coil: array (n, magnetometers, 3) of raw half-difference readings (nT).
moment_N: the coil's moment in N (A·m²): a 3-vector or an array (n, 3).
mag_positions_H: magnetometer positions in H (m), default ±0.5 m on the axis.
acc_sigma_mg, mag_sigma_nT: the Earth-field noise per reading (0 = the calibration's estimate);
coil_moment_sigma (relative), mag_position_sigma_m: the other input σ.
temperature_c: each epoch's temperature (°C; None for one without), for a calibration with
thermal terms: the readings compensated at it ("thermal" says how, as survey()).
Returns a dict: epoch, position_N (n, 3; m, north-east-down, coil relative to the reference
point), range_m, residual_nT, the unit's azimuth_deg/pitch_deg/roll_deg, quality ("ok" or
its reasons joined by ';'), reasons (per epoch the list of its reason codes: low_snr,
earth_field_qc, ambiguous, poor_fit, uncalibrated, magnetometers_disagree), and where the noise is known covariance_N (n, 3, 3; m²), sigma_N, the
horizontal 95 % ellipse (ellipse_major_m, ellipse_minor_m, ellipse_azimuth_deg) and snr (NaN
where unknown).)doc");

}

/// track_log (navigation).
void bind_track_log(py::module_& m) {
  m.def("track_log", [](const py::object& path, const py::object& calibration, double coil_frequency_hz, double mains_hz,
                        double window_s, const std::optional<Array>& coil_moment_N,
                        const std::optional<Array>& mag_positions_H, double coil_moment_sigma, double mag_position_sigma_m) {
        const std::optional<Calibration> cal = optional_calibration(calibration);
        TrackRunOptions o;
        o.demodulation.coil_frequency_hz = coil_frequency_hz;
        o.demodulation.mains_hz = mains_hz;
        o.window_s = window_s;
        if (coil_moment_N) o.coil_moment_N = vectors_of(*coil_moment_N, "coil_moment_N", 1).front();
        if (mag_positions_H) o.tracking.mag_positions_H = vectors_of(*mag_positions_H, "mag_positions_H", 0);
        o.moment_rel_sigma = coil_moment_sigma, o.mag_position_sigma_m = mag_position_sigma_m;
        const std::string file = path_of(path);
        TrackRun run;
        {
          py::gil_scoped_release nogil;
          run = track_log(file, cal ? &*cal : nullptr, o);
        }
        return tracking_dict(run); },
        py::arg("path"), py::arg("calibration") = py::none(), py::kw_only(),
        py::arg("coil_frequency_hz") = DemodulationOptions{}.coil_frequency_hz, py::arg("mains_hz") = DemodulationOptions{}.mains_hz,
        py::arg("window_s") = 0.0, py::arg("coil_moment_N") = py::none(), py::arg("mag_positions_H") = py::none(),
        py::arg("coil_moment_sigma") = 0.0, py::arg("mag_position_sigma_m") = 0.0,
        R"doc(Locates the coil for every epoch of a raw tracking log (formats.md, "Tracking log").

Each epoch is demodulated (level, drift, the coil's square wave, mains; synchronous with a
coil_state column, else frequency and phase estimated near coil_frequency_hz), and located by
the dipole fit weighted by the coil fields' covariance. Returns the dict of track() (epoch,
position_N, covariance_N, sigma_N, range_m, residual_nT, the unit's angles, the horizontal 95 %
ellipse, snr, quality) with coil_frequency_hz and samples per epoch.)doc");

}

/// read_log (io), dipole_field (navigation).

}  // namespace

void bind_tracking(py::module_& m) {
  bind_track(m);
  bind_track_log(m);
  m.def("read_log", [](const py::object& path) {
        const SensorLog log = read_sensor_log(path_of(path));
        std::vector<std::vector<Eigen::Vector3d>> earth, coil;
        std::vector<Eigen::Vector3d> moment;
        py::dict ids;
        std::vector<std::vector<std::string>> id_columns(log.id_names.size());
        for (const auto& r : log.rows) {
          earth.push_back(r.readings), coil.push_back(r.coil);
          moment.push_back(r.coil_moment_N.value_or(Eigen::Vector3d::Constant(kNaN)));
          for (std::size_t i = 0; i < r.ids.size(); ++i) id_columns[i].push_back(r.ids[i]);
        }
        for (std::size_t i = 0; i < log.id_names.size(); ++i) ids[py::str(log.id_names[i])] = id_columns[i];
        std::vector<std::string> names;
        for (const auto& t : log.triads) names.push_back(t.name);
        py::dict d;
        d["source"] = log.source, d["triads"] = names, d["coils"] = log.coils, d["ids"] = ids;
        d["readings"] = to_array(earth, log.triads.size());
        d["coil"] = to_array(coil, log.coils.size());
        d["coil_moment_N"] = to_array(moment);
        return d; },
        py::arg("path"), R"doc(Reads any recording with acc and magK columns (procedure or tracking, formats.md).

Returns a dict: triads, coils, ids (column name -> list of text), readings (n, triads, 3; mg,
nT), coil (n, coils, 3; nT), coil_moment_N (n, 3; A·m², NaN where absent).)doc");

  m.def("dipole_field", [](const Array& moment, const Array& r) {
        const Eigen::Vector3d b = dipole_field(vectors_of(moment, "moment", 1).front(), vectors_of(r, "r", 1).front());
        return to_array(std::vector<Eigen::Vector3d>{b}).reshape({py::ssize_t{3}}); },
        py::arg("moment"), py::arg("r"),
        "Field (nT) of a dipole of moment `moment` (A·m²) at offset `r` (m): 100 (3 (m·r̂) r̂ − m) / |r|³.");
}

}  // namespace hddcal::python
