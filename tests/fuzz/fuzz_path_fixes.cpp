// libFuzzer target: the FIXES.csv reader on arbitrary bytes (md in metres and in feet), and the
// fusion of every set it accepts with a straight 100 m path under one systematic azimuth term.
#include "fuzz_reader.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/io/io.hpp"
#include "hddcal/io/path_fixes.hpp"
#include "hddcal/navigation/borepath/path_fusion.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) {
    hddcal::StationUnits units;
    units.depth_to_m = text.size() % 2 == 1 ? 0.3048 : 1.0;
    const auto fixes = hddcal::parse_path_fixes(text, "fuzz", units);
    static const hddcal::ErrorModel model = hddcal::parse_error_model(
        "Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\nAZ,0.1,deg,S,0,0,1\n", "model");
    std::vector<hddcal::BoreStation> st;
    for (int k = 0; k <= 10; ++k) st.push_back({10.0 * k, 1.5, 0.3, ""});
    const hddcal::SiteReference ref;
    const hddcal::PathUncertaintyOptions o;
    try {
      return hddcal::fuse_fixes(st, hddcal::path_uncertainty(st, model, ref, o),
                                hddcal::path_term_errors(st, model, ref, o), fixes)
          .used;
    } catch (const hddcal::ArgumentError&) {  // a fix off the path: refused, as documented
      return 0;
    }
  });
}
