// Private to io: the one reader of JSON fields for every JSON format (calibration, BHA,
// reference, interference estimate, tracking truth). Each value is read with its key path, so
// that every error names where it stands ("sensors.mag2.offset[1]: expected a finite number").
#pragma once

#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <initializer_list>

#include "hddcal/core/errors.hpp"

namespace hddcal::detail {

class JsonFields {
 public:
  explicit JsonFields(std::string source) : source_(std::move(source)) {}

  /// An InputError of the file at `path` (a key path, "" for the whole document).
  [[nodiscard]] InputError error(const std::string& path, const std::string& what) const {
    return InputError(source_, 0, 0, path.empty() ? what : path + ": " + what);
  }
  /// `object[key]`; refused when `object` is not an object or has no `key`.
  const nlohmann::json& member(const nlohmann::json& object, const std::string& path, const char* key) const {
    if (!object.is_object()) throw error(path, "expected an object");
    const auto it = object.find(key);
    if (it == object.end()) throw error(join(path, key), "missing");
    return *it;
  }
  /// `object[key]`, or nullptr when there is none (an optional field).
  static const nlohmann::json* find(const nlohmann::json& object, const char* key) {
    if (!object.is_object()) return nullptr;
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }
  double number(const nlohmann::json& v, const std::string& path) const {
    if (!v.is_number()) throw error(path, "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) throw error(path, "expected a finite number");
    return x;
  }
  double number(const nlohmann::json& object, const std::string& path, const char* key) const {
    return number(member(object, path, key), join(path, key));
  }
  /// A finite number in lo…hi (`unit` as the message writes it: "m", "nT", "°"; may be empty).
  double number_in(const nlohmann::json& v, const std::string& path, double lo, double hi,
                   const char* unit = "") const {
    // a unit after a space, but degrees as 95°
    const std::string u = !*unit ? std::string() : std::string_view(unit) == "°" ? unit : fmt::format(" {}", unit);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw error(path, fmt::format("expected a number in {:g}…{:g}{}", lo, hi, u));
    const double x = v.get<double>();
    if (x < lo || x > hi) throw error(path, fmt::format("{:g}{} lies outside {:g}…{:g}{}", x, u, lo, hi, u));
    return x;
  }
  /// `object[key]` as number_in, or `fallback` when absent (nullopt: the key is optional).
  std::optional<double> optional_number_in(const nlohmann::json& object, const std::string& path, const char* key,
                                           double lo, double hi, const char* unit = "",
                                           std::optional<double> fallback = std::nullopt) const {
    const nlohmann::json* v = find(object, key);
    return v ? std::optional<double>(number_in(*v, join(path, key), lo, hi, unit)) : fallback;
  }
  std::string text(const nlohmann::json& v, const std::string& path) const {
    if (!v.is_string()) throw error(path, "expected a string");
    return v.get<std::string>();
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const nlohmann::json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != static_cast<std::size_t>(N))
      throw error(path, fmt::format("expected {} finite numbers", N));
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out[i] = number(v[static_cast<std::size_t>(i)], fmt::format("{}[{}]", path, i));
    return out;
  }
  /// An R × C matrix as R rows of C finite numbers (C = R unless given).
  template <int R, int C = R>
  Eigen::Matrix<double, R, C> matrix(const nlohmann::json& v, const std::string& path) const {
    if (!v.is_array() || v.size() != static_cast<std::size_t>(R)) throw error(path, fmt::format("expected {} rows", R));
    Eigen::Matrix<double, R, C> out;
    for (int r = 0; r < R; ++r)
      out.row(r) = vector<C>(v[static_cast<std::size_t>(r)], fmt::format("{}[{}]", path, r)).transpose();
    return out;
  }
  /// A matrix of any size: a non-empty array of equally long rows of finite numbers.
  Eigen::MatrixXd matrix(const nlohmann::json& v, const std::string& path) const {
    if (!v.is_array() || v.empty() || !v[0].is_array() || v[0].empty())
      throw error(path, "expected an array of rows of numbers");
    Eigen::MatrixXd out(static_cast<Eigen::Index>(v.size()), static_cast<Eigen::Index>(v[0].size()));
    for (std::size_t r = 0; r < v.size(); ++r) {
      const std::string row = fmt::format("{}[{}]", path, r);
      if (!v[r].is_array() || v[r].size() != v[0].size())
        throw error(row, fmt::format("expected {} numbers, as the first row", v[0].size()));
      for (std::size_t c = 0; c < v[r].size(); ++c)
        out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = number(v[r][c], fmt::format("{}[{}]", row, c));
    }
    return out;
  }
  static std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
  /// Refuses a key of `object` (at `path`) that is none of `known`, naming the nearest known
  /// key where one is near ("did you mean `coils`?"): a misspelt key is never ignored.
  void only_keys(const nlohmann::json& object, const std::string& path, std::initializer_list<std::string_view> known) const;
  /// A file name: a string without control characters (a NUL would cut the path where it
  /// stands, and another file would be read).
  std::string file_name(const nlohmann::json& v, const std::string& path) const;

 private:
  std::string source_;
};

}  // namespace hddcal::detail
