// libFuzzer target: the interference estimate JSON reader on arbitrary bytes.
#include "fuzz_reader.hpp"
#include "hddcal/io/interference_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) { return hddcal::parse_interference_summary(text, "fuzz"); });
}
