// libFuzzer target: the IAGA-2002 reader (a base station's record) on arbitrary bytes.
#include "fuzz_reader.hpp"
#include "hddcal/io/iaga2002.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) { return hddcal::parse_iaga2002(text, "fuzz"); });
}
