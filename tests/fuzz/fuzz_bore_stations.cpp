// libFuzzer target: the survey-stations reader on arbitrary bytes (in metres and in feet),
// and the minimum-curvature path of every set it accepts.
#include "fuzz_reader.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/navigation/borepath/bore_path.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) {
    hddcal::SiteReference ref;
    ref.feet = text.size() % 2 == 1;
    const auto s = hddcal::parse_bore_stations(text, "fuzz", ref);
    return hddcal::minimum_curvature(s);
  });
}
