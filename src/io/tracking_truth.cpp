// The truth of simulated tracking recordings: reader and writer.
#include "hddcal/io/tracking_truth.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "io/csv.hpp"
#include "hddcal/core/errors.hpp"
#include "io/json_fields.hpp"
#include "io/json_input.hpp"
#include "hddcal/core/rotation.hpp"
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

std::string tracking_truth_to_json(const std::vector<TrackingTruthEpoch>& epochs, const TrackingTruthConditions& c) {
  nlohmann::ordered_json e = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < epochs.size(); ++k) {
    const TrackingTruthEpoch& t = epochs[k];
    e.push_back({{"epoch", k}, {"distance_m", t.position_N.norm()}, {"north_m", t.position_N[0]},
                 {"east_m", t.position_N[1]}, {"down_m", t.position_N[2]}, {"azimuth_deg", rad2deg(t.pose_rad[0])},
                 {"pitch_deg", rad2deg(t.pose_rad[1])}, {"roll_deg", rad2deg(t.pose_rad[2])},
                 {"moment_N", {t.moment_N[0], t.moment_N[1], t.moment_N[2]}}});
  }
  const nlohmann::ordered_json cfg = {
      {"moment", c.moment_Am2},           {"fs", c.rate_hz},
      {"window_s", c.window_s},           {"f_coil", c.coil_frequency_hz},
      {"sync", c.synchronous},            {"f_err", c.synchronous ? 0.0 : c.frequency_error},
      {"mag_noise", c.mag_noise_nT},      {"acc_noise", c.acc_noise_mg},
      {"mains_nT", c.mains_nT},           {"drift_nT_min", c.drift_nT_per_min},
      {"tau_s", c.settle_tau_s}};
  return nlohmann::ordered_json{{"epochs", e}, {"cfg", cfg}}.dump(1) + "\n";
}

}  // namespace hddcal
