// libFuzzer target: a survey run read from arbitrary bytes (any recording with triads, as the
// sensor-log reader takes it) and the drill string's interference estimated from every run it
// accepts, in the mode the input's size picks (auto, dual, msa), with the BHA of the spec's
// geometry and a reference field: the estimate returns or throws one of hddcal's typed errors
// (InconsistentError for readings its model cannot fit), never aborts in the solver.
#include "fuzz_reader.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/survey/interference.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) {
    const hddcal::SensorLog log = hddcal::parse_sensor_log(text, "fuzz");
    std::vector<std::vector<Eigen::Vector3d>> readings;
    for (const auto& r : log.rows) readings.push_back(r.readings);
    hddcal::InterferenceOptions o;
    static constexpr hddcal::InterferenceMode kModes[] = {hddcal::InterferenceMode::Auto, hddcal::InterferenceMode::Dual,
                                                          hddcal::InterferenceMode::Msa};
    o.mode = kModes[text.size() % 3];
    hddcal::BhaGeometry bha;
    bha.magnetometers = {"mag1", "mag2"};
    bha.positions_m = {0.5, -0.5};
    bha.steel_behind_m = -2.5;
    bha.steel_ahead_m = 2.0;
    o.bha = bha;
    o.max_iterations = 30;
    const hddcal::ReferencePrior ref{48332.0, hddcal::deg2rad(65.556), 138.0, hddcal::deg2rad(0.2)};
    return static_cast<int>(hddcal::estimate_interference(log.triads, readings, ref, o).terms.size());
  });
}
