// libFuzzer target: the sensor_log reader on arbitrary bytes. It must return or throw one of hddcal's
// typed errors (InputError for bad input); any other exception, a crash, a leak or undefined
// behaviour (ASan + UBSan) is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hddcal/core/errors.hpp"
#include "hddcal/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)hddcal::parse_sensor_log(text, "fuzz");
  } catch (const hddcal::Error&) {
  }
  return 0;
}
