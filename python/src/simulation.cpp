// Python bindings: the procedure simulator.
#include <array>
#include <optional>

#include "convert.hpp"

namespace hddcal::python {

namespace {

/// simulate (simulation).

}  // namespace

void bind_simulation(py::module_& m) {
  const SimulationSpec d;
  m.def("simulate", [](const std::string& preset, std::uint64_t seed, int roll_steps, int azimuth_steps,
                       double acc_noise_mg, double mag_noise_nT, double step_error_deg, double tilt_deg,
                       double pointing_nT, double gradient_nT, double drift_nT, double gravity_mg, bool blank_angles,
                       const std::optional<std::uint64_t>& unit_seed, const py::dict& turn) {
        SimulationSpec s = simulation_preset(preset_from_string(preset), unit_seed.value_or(seed));
        for (const auto& [name, d] : turn) {
          const auto v = d.cast<std::array<double, 3>>();  // (azimuth, pitch, roll) deg
          turn_triad(s, name.cast<std::string>(), Eigen::Vector3d(v[0], v[1], v[2]));
        }
        s.seed = seed, s.roll_steps = roll_steps, s.azimuth_steps = azimuth_steps;
        s.acc_noise_mg = acc_noise_mg, s.mag_noise_nT = mag_noise_nT, s.step_error_deg = step_error_deg;
        s.tilt_deg = tilt_deg, s.pointing_nT = pointing_nT, s.gradient_nT = gradient_nT, s.drift_nT = drift_nT;
        s.gravity_mg = gravity_mg, s.blank_angles = blank_angles;
        const Simulation sim = simulate_procedure(s);
        return py::make_tuple(sim.recording, json_loads(truth_to_json(sim))); },
        py::arg("preset") = "paper", py::arg("seed") = 1, py::kw_only(), py::arg("roll_steps") = d.roll_steps,
        py::arg("azimuth_steps") = d.azimuth_steps, py::arg("acc_noise_mg") = d.acc_noise_mg,
        py::arg("mag_noise_nT") = d.mag_noise_nT, py::arg("step_error_deg") = d.step_error_deg,
        py::arg("tilt_deg") = d.tilt_deg, py::arg("pointing_nT") = d.pointing_nT, py::arg("gradient_nT") = d.gradient_nT,
        py::arg("drift_nT") = d.drift_nT, py::arg("gravity_mg") = d.gravity_mg, py::arg("blank_angles") = d.blank_angles,
        py::arg("unit_seed") = py::none(), py::arg("turn") = py::dict(),
        R"doc(Simulates the paper's procedure (a roll turn, then an azimuth turn).

preset: "paper" (Table 1 misalignments), "random" (uniform ±3°) or "aligned".
The conditions are σ values: noise per step (mg, nT), step angles about nominal (deg), turntable
tilt per axis component (deg), x field from pointing off magnetic West (nT), each
magnetometer's own field (nT), linear drift per rotation (nT). unit_seed draws the unit from it
and the procedure from seed (the same unit calibrated again); turn {"mag1": (az, pitch, roll)}
adds degrees to a triad's misalignment (a unit that moved). Returns (Recording, truth dict)
with the truth in the layout of the shared examples' *.truth.json (angles in degrees).)doc");
}

}  // namespace hddcal::python
