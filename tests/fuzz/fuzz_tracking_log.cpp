// libFuzzer target: a raw tracking log as `track` takes it: the sniffing that tells it from a
// half-sum recording (is_tracking_log, which must read no more than its bounded header lines),
// then the streaming reader and each epoch's demodulation.
#include <cstdlib>

#include "fuzz_reader.hpp"
#include "hddcal/io/tracking_log.hpp"
#include "hddcal/navigation/tracking/demodulation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_file_reader(data, size, [](const std::string& path) {
    if (!hddcal::is_tracking_log(path)) return 0;
    std::vector<hddcal::Triad> triads;
    std::size_t epochs = 0;
    hddcal::read_tracking_log(
        path, 1.0, [&](const std::vector<hddcal::Triad>& t, bool) { triads = t; },
        [&](const hddcal::EpochSamples& e) {
          (void)hddcal::demodulate_epoch(triads, e, hddcal::DemodulationOptions{}, path);
          ++epochs;
        });
    return static_cast<int>(epochs);
  });
}
