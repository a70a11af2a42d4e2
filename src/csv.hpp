// Private CSV helpers shared by the readers: a strict tokenizer that keeps line and column of
// every field, and number parsing with fast_float.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/recording.hpp"

namespace hddcal::csv {

struct Row {
  std::size_t line = 0;                  ///< 1-based line number in the file
  std::vector<std::string_view> fields;  ///< trimmed fields (views into the text)
  std::vector<std::size_t> positions;    ///< 1-based column of each field
};

struct Header {
  std::size_t line = 0;
  std::vector<std::string> names;
  std::vector<std::size_t> positions;
};

struct Table {
  Header header;
  std::vector<Row> rows;
};

/// Splits CSV text: a UTF-8 BOM and `\r\n` are accepted, lines starting with '#' and blank
/// lines are skipped, the first other line is the header. Every row must have as many fields
/// as the header. Rejects binary data (NUL or control bytes). Throws InputError. The views in
/// the rows point into `text`, which must outlive the table.
Table parse(std::string_view text, const std::string& source);

/// Parses a finite floating-point number that fills the whole field (fast_float).
double parse_number(std::string_view field, const std::string& source, std::size_t line,
                    std::size_t column, const char* what);

/// Reads a whole file; throws InputError (line 0) when it cannot be opened or read.
std::string read_text(const std::filesystem::path& path);

std::string lower(std::string_view s);

/// Triads found in a header: prefix → column of x, y, z, for the prefixes "acc", "magK" and
/// "coilK". Throws InputError at the header when a triad lacks a component.
struct TriadColumns {
  std::string name;
  std::size_t col[3];
};
std::vector<TriadColumns> find_triads(const Header& header, const std::string& source,
                                      const std::string& family);

/// The unit's triads: the accelerometer ("acc") first, then the magnetometers ("magK") in
/// numeric order. Throws InputError at the header when either is missing.
struct UnitTriad {
  Triad triad;
  TriadColumns columns;
};
std::vector<UnitTriad> find_unit_triads(const Header& header, const std::string& source);

}  // namespace hddcal::csv
