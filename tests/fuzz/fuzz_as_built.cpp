// libFuzzer target: the AS_BUILT.csv reader on arbitrary bytes (with a σ given and without), and
// the separation of every line it accepts from a straight 100 m bore.
#include "fuzz_reader.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/as_built_csv.hpp"
#include "hddcal/navigation/borepath/separation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return fuzz_reader(data, size, [](std::string_view text) {
    const std::optional<double> sigma = text.size() % 2 == 1 ? std::optional<double>(0.5) : std::nullopt;
    const hddcal::AsBuiltLine line = hddcal::parse_as_built(text, "fuzz.csv", sigma);
    hddcal::WellArcs bore;
    for (int k = 0; k <= 10; ++k) {
      bore.stations.push_back({10.0 * k, 1.5, 0.3, ""});
      bore.position_N.push_back(10.0 * k * Eigen::Vector3d(std::sin(1.5) * std::cos(0.3), std::sin(1.5) * std::sin(0.3), std::cos(1.5)));
      bore.covariance_N.push_back(Eigen::Matrix3d::Identity() * 0.01 * k);
    }
    return static_cast<int>(hddcal::separation(bore, hddcal::polyline_arcs(line), {}).size());
  });
}
