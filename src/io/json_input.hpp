// Private: JSON input with the errors of formats.md (file:line:column).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "hddcal/core/errors.hpp"

namespace hddcal::detail {

/// Parses JSON text; a syntax error becomes an InputError at its line and column.
inline nlohmann::json parse_json(std::string_view text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::size_t line = 1, col = 1;  // the byte offset as line and column
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') ++line, col = 1;
      else ++col;
    }
    throw InputError(source, line, col, "not valid JSON");
  }
}

}  // namespace hddcal::detail
