// The truth of simulated tracking recordings (the shared examples' *.tracking.truth.json).
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "io/csv.hpp"
#include "hddcal/core/errors.hpp"
#include "io/json_input.hpp"
#include "hddcal/io/io.hpp"

namespace hddcal {

std::vector<Eigen::Vector3d> parse_tracking_truth(std::string_view text, const std::string& source) {
  nlohmann::json root = detail::parse_json(text, source);
  // An array of epochs, or an object with one under "epochs" (the tracking logs' truth).
  const nlohmann::json& j = root.is_object() && root.contains("epochs") ? root["epochs"] : root;
  if (!j.is_array()) throw InputError(source, 1, 1, "expected an array of epochs with north_m, east_m, down_m");
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& e = j[i];
    Eigen::Vector3d p;
    int a = 0;
    for (const char* key : {"north_m", "east_m", "down_m"}) {
      if (!e.is_object() || !e.contains(key) || !e[key].is_number())
        throw InputError(source, 0, 0, fmt::format("epoch {} (array element {}): missing number '{}'", i, i, key));
      p[a++] = e[key].get<double>();
    }
    out.push_back(p);
  }
  return out;
}

std::vector<Eigen::Vector3d> read_tracking_truth(const std::filesystem::path& path) {
  return parse_tracking_truth(csv::read_text(path, csv::kMaxSensorLogBytes), path.string());
}

}  // namespace hddcal
