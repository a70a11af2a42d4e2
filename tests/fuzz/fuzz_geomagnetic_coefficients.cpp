// libFuzzer target: the COF reader on arbitrary bytes, and the field of every model it accepts
// at a site and date (a degree up to 30, any coefficients within its bounds).
#include "fuzz_reader.hpp"
#include "hddcal/io/geomagnetic_coefficients.hpp"
#include "hddcal/navigation/survey/geomagnetic_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) {
    const hddcal::GeomagneticModel model(hddcal::parse_geomagnetic_coefficients(text, "fuzz"));
    return model.field({50.0, 14.0, 300.0}, model.valid_from() + 1.0, true).total_nT;
  });
}
