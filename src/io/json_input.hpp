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
  } catch (const nlohmann::json::exception& e) {
    // out_of_range 406: a number beyond a double (1e400); the only other error parse() raises.
    throw InputError(source, 0, 0, e.id == 406 ? "a number too large for a double" : "not valid JSON");
  }
}

}  // namespace hddcal::detail
