#include "hddcal/core/errors.hpp"

#include <fmt/format.h>

namespace hddcal {
namespace {
std::string format_location(const std::string& file, std::size_t line, std::size_t column,
                            const std::string& what) {
  if (line == 0) return fmt::format("{}: {}", file, what);
  if (column == 0) return fmt::format("{}:{}: {}", file, line, what);
  return fmt::format("{}:{}:{}: {}", file, line, column, what);
}
}  // namespace

InputError::InputError(std::string file, std::size_t line, std::size_t column, std::string what)
    : Error(format_location(file, line, column, what)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      message_(std::move(what)) {}

namespace {
/// The length of the valid UTF-8 sequence at `text[i]`, 0 where there is none.
std::size_t utf8_length(std::string_view text, std::size_t i) {
  const auto c = static_cast<unsigned char>(text[i]);
  const std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return 0;
  return n;
}
}  // namespace

bool is_valid_utf8(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8_length(text, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string excerpt(std::string_view raw, std::size_t max) {
  // One line of text whatever the value holds: control characters as spaces, bytes that are no
  // UTF-8 as '?' (a damaged file's bytes echoed to a terminal).
  std::string clean;
  clean.reserve(raw.size());
  for (std::size_t i = 0; i < raw.size();) {
    const std::size_t n = utf8_length(raw, i);
    if (n == 0) {
      clean += '?', ++i;
      continue;
    }
    const auto c = static_cast<unsigned char>(raw[i]);
    if (n == 1 && (c < 0x20 || c == 0x7f)) clean += ' ';
    else clean.append(raw.substr(i, n));
    i += n;
  }
  const std::string_view text = clean;
  if (text.size() <= max) return std::string(text);
  std::size_t cut = max;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // a whole UTF-8 character
  return std::string(text.substr(0, cut)) + "… (" + std::to_string(text.size()) + " characters)";
}

}  // namespace hddcal
