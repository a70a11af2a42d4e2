// Python bindings: calibrate, its options, and calibrations to and from files.
#include "convert.hpp"

namespace hddcal::python {

namespace {

/// calibrate, load_calibration, correct (estimation).

/// calibrate's `nonlinear`: "auto", "off" or {triad: degree or "D+xy"}.
void set_nonlinear(MlOptions& o, const py::object& nonlinear) {
  if (py::isinstance<py::str>(nonlinear)) {
    const auto text = nonlinear.cast<std::string>();
    if (text == "off") o.nonlinear_auto = false;
    else if (text != "auto") throw ArgumentError("nonlinear: '" + text + "' is not auto, off or a dict of degrees");
  } else if (py::isinstance<py::dict>(nonlinear)) {
    for (const auto& [name, terms] : nonlinear.cast<py::dict>())
      o.nonlinear_shape.emplace_back(py::str(name).cast<std::string>(), parse_nonlinear_shape(py::str(terms).cast<std::string>()));
  } else {
    throw ArgumentError("nonlinear: expected \"auto\", \"off\" or a dict {triad: degree or \"4+xy\"}");
  }
}

/// A procedure: a Recording, or the path of a procedure CSV (read and checked as the CLI does).
Recording recording_of(const py::object& recording) {
  if (py::isinstance<Recording>(recording)) return recording.cast<Recording>();
  if (py::isinstance<py::str>(recording) || py::hasattr(recording, "__fspath__")) return read_procedure(path_of(recording));
  throw ArgumentError("recording: expected a Recording or the path of a procedure CSV");
}

/// load_calibration, correct (io, core).

}  // namespace

void bind_calibration(py::module_& m) {
  m.def("calibrate", [](const py::object& recording, const std::string& method, double acc_sigma_mg, double mag_sigma_nT,
                        bool estimate_tilt, bool compute_covariance, const std::string& scalar, double huber_sigma,
                        double gravity_mg, const py::object& nonlinear, const py::object& thermal,
                        std::optional<double> t_ref_c) {
        CalibrationOptions o;
        o.thermal.reference_c = t_ref_c;
        const auto m = method_from_string(method);
        if (!m) throw ArgumentError("method: '" + method + "' is not ml or paper");
        const auto sm = scalar_mode_from_string(scalar);
        if (!sm) throw ArgumentError("scalar: '" + scalar + "' is not on, off or auto");
        o.method = *m;
        o.ml.acc_sigma_mg = acc_sigma_mg, o.ml.mag_sigma_nT = mag_sigma_nT;
        o.ml.estimate_tilt = estimate_tilt, o.ml.compute_covariance = compute_covariance;
        o.ml.scalar = *sm;
        o.ml.huber_sigma = huber_sigma, o.ml.gravity_mg = gravity_mg;
        set_nonlinear(o.ml, nonlinear);
        o.paper.compute_covariance = compute_covariance;
        o.validate();
        const Recording r = recording_of(recording);
        const std::optional<Recording> chamber = thermal.is_none() ? std::nullopt : std::optional<Recording>(recording_of(thermal));
        if (!chamber && t_ref_c) throw ArgumentError("t_ref_c: only with a thermal recording");
        Calibration c;
        {
          py::gil_scoped_release nogil;
          c = chamber ? calibrate(r, *chamber, o) : calibrate(r, o);
        }
        return json_loads(calibration_to_json(c, &r)); },
        py::arg("recording"), py::arg("method") = "ml", py::kw_only(), py::arg("acc_sigma_mg") = 0.0,
        py::arg("mag_sigma_nT") = 0.0, py::arg("estimate_tilt") = true, py::arg("compute_covariance") = true,
        py::arg("scalar") = "auto", py::arg("huber_sigma") = MlOptions{}.huber_sigma,
        py::arg("gravity_mg") = MlOptions{}.gravity_mg, py::arg("nonlinear") = "auto", py::arg("thermal") = py::none(),
        py::arg("t_ref_c") = py::none(),
        R"doc(Calibrates the unit from a procedure recording (a Recording or a CSV path).

method: "ml" (joint maximum likelihood, default) or "paper" (Zikmund & Včelák eqs. 3, 6).
acc_sigma_mg, mag_sigma_nT: noise σ per component (mg, nT); 0 = estimate from the residuals.
scalar: "on", "off" or "auto" (on with static shots): also estimate sensitivities and
non-orthogonality; static shots, several roll groups or scalar="on" select the general model.
huber_sigma: robust loss threshold on |r|/σ per step (0 = least squares).
gravity_mg: gravity that sets the accelerometer's scale when scalar is on (mg).
nonlinear: the general model's non-linear terms: "auto" (cross-validation over the roll groups
chooses each triad's Legendre degree and cross-coupling), "off", or {triad: terms} to fix them,
terms a degree 1-4 or a string "D", "D+xy", "D+xz" (a cross-coupling x·y, y·z, z·x or x·z,
y·x, z·y, core/nonlinearity.hpp).
thermal: a thermal chamber recording (a Recording or a CSV path: static shots with
temperature_c at several temperatures): each triad's offset and sensitivity drift as
polynomials in T − T_ref, the degrees chosen by leaving one temperature out (the calibration's
"thermal"). t_ref_c: the procedure's temperature (°C; default its temperature_c column).
Returns the calibration as a dict: the JSON of formats.md ("hddcal.calibration.v1"), angles in
degrees, offsets in the triad's unit, misalignment C_sensor_housing per triad.
Raises ObservabilityError when the recording cannot determine the parameters.)doc");
}

void bind_calibration_io(py::module_& m) {
  m.def("load_calibration", [](const py::object& path) {
        const Calibration c = read_calibration(path_of(path));
        return json_loads(calibration_to_json(c)); },
        py::arg("path"), "Reads a calibration JSON file (validated) as a dict.");

  m.def("correct", [](const py::object& calibration, const std::string& triad, const Array& readings) {
        const Calibration c = calibration_of(calibration);
        const TriadCalibration& t = c.triad(triad);
        const auto b = readings.request();
        const std::size_t n = b.ndim == 2 ? static_cast<std::size_t>(b.shape[0]) : 1;
        if (!((b.ndim == 2 && b.shape[1] == 3) || (b.ndim == 1 && b.shape[0] == 3)))
          throw ArgumentError("readings: expected an array of shape (n, 3)");
        std::vector<Eigen::Vector3d> out;
        for (const auto& v : vectors_of(Array(readings).reshape({py::ssize_t(n), py::ssize_t{3}}), "readings", n))
          out.push_back(t.to_housing(v));
        Array a = to_array(out);
        return b.ndim == 1 ? Array(a.reshape({py::ssize_t{3}})) : a; },
        py::arg("calibration"), py::arg("triad"), py::arg("readings"),
        R"doc(Corrected readings of one triad in the housing frame H: f_H = C_sensor_housingᵀ K⁻¹ (m − o), K = I without a scalar calibration.

readings: array (n, 3) or (3,), the triad's unit (mg or nT), sensor frame. Returns the same shape.)doc");
}

}  // namespace hddcal::python
