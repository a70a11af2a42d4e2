// Shared helpers of the test suite.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace hddcal::test {

inline std::filesystem::path data(const std::string& name) {
  return std::filesystem::path(HDDCAL_TEST_DATA) / name;
}

inline nlohmann::json read_json(const std::string& name) {
  std::ifstream in(data(name));
  return nlohmann::json::parse(in);
}

}  // namespace hddcal::test
