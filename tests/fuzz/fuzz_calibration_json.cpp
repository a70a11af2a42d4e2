// libFuzzer target: the calibration_json reader on arbitrary bytes (fuzz_reader.hpp).
#include "fuzz_reader.hpp"
#include "hddcal/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) { return hddcal::calibration_from_json(text, "fuzz"); });
}
