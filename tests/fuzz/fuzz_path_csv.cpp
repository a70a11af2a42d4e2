// libFuzzer target: the PATH.csv reader (a path hddcal wrote, read back as an offset) on
// arbitrary bytes, md in metres and in feet, and the arcs of every path it accepts searched for
// the closest point to a point beside it.
#include "fuzz_reader.hpp"
#include "hddcal/io/path_csv.hpp"
#include "hddcal/navigation/borepath/well_arcs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) {
    const hddcal::WrittenPath p = hddcal::parse_path_csv(text, "fuzz.csv", text.size() % 2 == 1 ? 0.3048 : 1.0);
    const hddcal::WellArcs w = hddcal::well_arcs(p);
    const hddcal::ArcIndex index(w);
    return static_cast<int>(index.nearest(Eigen::Vector3d(10.0, 5.0, 3.0)).md_m);
  });
}
