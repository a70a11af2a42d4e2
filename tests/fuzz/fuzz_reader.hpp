// The body every reader's fuzz target shares: the reader on arbitrary bytes must return or
// throw one of hddcal's typed errors (InputError for bad input); any other exception, a crash,
// a leak or undefined behaviour (ASan + UBSan) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hddcal/core/errors.hpp"

template <typename Reader>
int fuzz_reader(const std::uint8_t* data, std::size_t size, Reader read) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)read(text);
  } catch (const hddcal::Error&) {
  }
  return 0;
}
