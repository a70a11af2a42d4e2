// Internal, shared with the layers above (every layer's to_string): the names of an enum's
// values, for to_string and its inverse (one table per enum).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>
#include <utility>

namespace hddcal::detail {

template <typename E, std::size_t N>
using EnumNames = std::array<std::pair<E, const char*>, N>;

template <typename E, std::size_t N>
const char* enum_name(const EnumNames<E, N>& names, E value) {
  for (const auto& [e, name] : names)
    if (e == value) return name;
  return "?";
}

template <typename E, std::size_t N>
std::optional<E> enum_from_name(const EnumNames<E, N>& names, std::string_view text) {
  for (const auto& [e, name] : names)
    if (text == name) return e;
  return std::nullopt;
}

}  // namespace hddcal::detail
