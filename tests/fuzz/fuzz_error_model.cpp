// libFuzzer target: the OWSG error-model reader on arbitrary bytes, and every model it
// accepts evaluated along a short well through vertical, build and turn (its formulas run).
#include "fuzz_reader.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/navigation/borepath/path_uncertainty.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<hddcal::BoreStation> well{{0, 0, 0, "0"},
                                                     {30, 0, 0, "30"},
                                                     {60, hddcal::deg2rad(3), hddcal::deg2rad(40), "60"},
                                                     {90, hddcal::deg2rad(9), hddcal::deg2rad(350), "90"},
                                                     {120, hddcal::deg2rad(90), hddcal::deg2rad(10), "120"}};
  return fuzz_reader(data, size, [](std::string_view text) {
    const hddcal::ErrorModel m = hddcal::parse_error_model(text, "fuzz");
    return hddcal::path_uncertainty(well, m, hddcal::SiteReference{}, hddcal::options_for(m));
  });
}
