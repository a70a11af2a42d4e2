#include "hddcal/io/interference_json.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>

#include "hddcal/core/errors.hpp"
#include "io/csv.hpp"
#include "io/json_fields.hpp"
#include "io/json_input.hpp"

namespace hddcal {
namespace {

/// An estimate's file holds θ's covariance and a map per magnetometer: a few kB; its station
/// list grows with the run (10⁶ stations ≈ 100 MB at most).
constexpr std::uintmax_t kMaxEstimateBytes = std::uintmax_t{256} << 20;

}  // namespace

InterferenceSummary parse_interference_summary(std::string_view text, const std::string& source) {
  const nlohmann::json j = detail::parse_json(text, source);
  if (!j.is_object() || !j.contains("format") || j["format"] != "hddcal.interference.v1")
    throw InputError(source, 0, 0, "'format' must be \"hddcal.interference.v1\" (survey --interference-out)");
  const detail::JsonFields in(source);
  for (const char* key : {"mode", "theta", "field_map", "terms"}) in.member(j, "", key);
  const Eigen::MatrixXd cov = in.matrix(in.member(j["theta"], "theta", "covariance"), "theta.covariance");
  if (cov.rows() != cov.cols()) throw InputError(source, 0, 0, "'theta.covariance' must be square");
  if (!j["field_map"].is_object() || j["field_map"].empty())
    throw InputError(source, 0, 0, "'field_map' must name the magnetometers' maps");
  Eigen::RowVectorXd r = Eigen::RowVectorXd::Zero(cov.cols());
  for (const auto& [name, map] : j["field_map"].items()) {
    const Eigen::MatrixXd m = in.matrix(map, "field_map." + name);
    if (m.rows() != 3 || m.cols() != cov.cols())
      throw InputError(source, 0, 0, fmt::format("'field_map.{}' must be 3 × {}", csv::excerpt(name), cov.cols()));
    r += m.row(0) / static_cast<double>(j["field_map"].size());
  }
  InterferenceSummary s;
  s.mode = j["mode"].is_string() ? j["mode"].get<std::string>() : "";
  if (s.mode != "auto" && s.mode != "dual" && s.mode != "msa")
    throw InputError(source, 0, 0,
                     fmt::format("'mode' must be \"auto\", \"dual\" or \"msa\" (the mode an estimate was made in), not {}",
                                 csv::excerpt(j["mode"].dump())));
  for (Eigen::Index i = 0; i < cov.rows(); ++i) {
    if (!(cov(i, i) >= 0)) throw InputError(source, 0, 0, fmt::format("'theta.covariance': a negative variance on row {}", i + 1));
    for (Eigen::Index k = 0; k < i; ++k)
      if (std::abs(cov(i, k) - cov(k, i)) > 1e-9 * std::sqrt(cov(i, i) * cov(k, k)) + 1e-300)
        throw InputError(source, 0, 0, fmt::format("'theta.covariance' is not symmetric (row {}, column {})", i + 1, k + 1));
  }
  if (!j["terms"].is_array()) throw InputError(source, 0, 0, "'terms' must be an array");
  for (std::size_t i = 0; i < j["terms"].size(); ++i) {
    const auto& t = j["terms"][i];
    const std::string at = fmt::format("terms[{}]", i);
    in.number(t, at, "value");
    if (const double sigma = in.number(t, at, "sigma"); sigma < 0)
      throw in.error(at + ".sigma", fmt::format("a standard deviation must be ≥ 0, not {:g}", sigma));
  }
  const double var = (r * cov * r.transpose()).value();
  if (!std::isfinite(var) || var < 0) throw InputError(source, 0, 0, "'theta.covariance' gives no finite σ");
  s.mean_axial_sigma_nT = std::sqrt(var);
  if (j.contains("field_H_nT")) {
    if (!j["field_H_nT"].is_object()) throw InputError(source, 0, 0, "'field_H_nT' must name each magnetometer's correction");
    for (const auto& [name, v] : j["field_H_nT"].items()) {
      const Eigen::Vector3d d = in.vector<3>(v, "field_H_nT." + csv::excerpt(name));
      if (d.norm() > 1e5)
        throw InputError(source, 0, 0, fmt::format("'field_H_nT.{}' beyond 100 000 nT", csv::excerpt(name)));
      s.field_H_nT.emplace_back(name, d);
    }
  }
  for (const auto& t : j["terms"])
    if (t.is_object() && t.contains("name") && t["name"].is_string() &&
        t["name"].get<std::string>().ends_with("axial field") && t.contains("determined"))
      s.determined &= t["determined"] == true;
  return s;
}

InterferenceSummary read_interference_summary(const std::filesystem::path& path) {
  return parse_interference_summary(csv::read_text(path, kMaxEstimateBytes), path.string());
}

}  // namespace hddcal
