// The truth of simulated tracking recordings (the shared examples' *.tracking.truth.json).
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "io/csv.hpp"
#include "hddcal/core/errors.hpp"
#include "io/json_fields.hpp"
#include "io/json_input.hpp"
#include "hddcal/io/io.hpp"

namespace hddcal {

std::vector<Eigen::Vector3d> parse_tracking_truth(std::string_view text, const std::string& source) {
  nlohmann::json root = detail::parse_json(text, source);
  // An array of epochs, or an object with one under "epochs" (the tracking logs' truth).
  const nlohmann::json& j = root.is_object() && root.contains("epochs") ? root["epochs"] : root;
  if (!j.is_array()) throw InputError(source, 1, 1, "expected an array of epochs with north_m, east_m, down_m");
  const detail::JsonFields in(source);
  std::vector<Eigen::Vector3d> out;
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string at = fmt::format("epochs[{}]", i);
    out.emplace_back(in.number(j[i], at, "north_m"), in.number(j[i], at, "east_m"), in.number(j[i], at, "down_m"));
  }
  return out;
}

std::vector<Eigen::Vector3d> read_tracking_truth(const std::filesystem::path& path) {
  return parse_tracking_truth(csv::read_text(path, csv::kMaxSensorLogBytes), path.string());
}

}  // namespace hddcal
