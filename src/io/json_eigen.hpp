// Internal, shared with the layers above (output's JSON; nlohmann types, so never public):
// Eigen vectors and matrices as JSON arrays (rows of a matrix as arrays).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace hddcal::detail {

template <typename Derived>
nlohmann::ordered_json to_json_array(const Eigen::MatrixBase<Derived>& m) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  if (m.cols() == 1) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) out.push_back(m(i, 0));
    return out;
  }
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    out.push_back(row);
  }
  return out;
}

}  // namespace hddcal::detail
