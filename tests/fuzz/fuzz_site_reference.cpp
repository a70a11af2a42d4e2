// libFuzzer target: the site-reference JSON reader on arbitrary bytes.
#include "fuzz_reader.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/site_reference_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) { return hddcal::parse_site_reference(text, "fuzz"); });
}
