// CSV as the shared formats have it: one field written as RFC 4180 has it, for every writer;
// one row as read, for the streaming readers' callbacks.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hddcal {

/// One row of a CSV file as read: its line, each field's text (trimmed; views into the text
/// read, valid only while the reader's callback runs) and each field's 1-based character
/// column, for messages that point at the cell.
struct CsvRow {
  std::size_t line = 0;
  std::vector<std::string_view> fields;
  std::vector<std::size_t> positions;
};

/// `text` as one CSV field: as it is, or quoted (its quotes doubled) when it holds a comma, a
/// quote, a line break or leading or trailing blanks, so that a reader gets `text` back.
std::string csv_field(std::string_view text);

}  // namespace hddcal
