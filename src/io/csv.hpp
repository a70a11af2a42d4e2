// Private CSV helpers shared by the readers: a strict tokenizer that keeps line and column of
// every field, and number parsing with fast_float.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/io/csv_field.hpp"

namespace hddcal::csv {

/// A row as read (io/csv_field.hpp): line, trimmed fields, their 1-based columns.
using Row = CsvRow;

struct Header {
  std::size_t line = 0;
  std::vector<std::string> names;
  std::vector<std::size_t> positions;
};

struct Table {
  Header header;
  std::vector<Row> rows;
};

/// The line-by-line rules of every reader: a UTF-8 BOM on line 1 and `\r\n` are accepted,
/// lines starting with '#' and blank lines are skipped, the first other line is the header,
/// every row must have as many fields as the header, control bytes and lines longer than
/// kMaxLineBytes are refused (InputError).
class LineParser {
 public:
  explicit LineParser(std::string source);
  /// One line (without its '\n'); true when it is a data row, then in `row` (views into `line`).
  bool feed(std::string_view line, std::size_t line_no, Row& row);
  bool has_header() const { return have_header_; }
  const Header& header() const { return header_; }
  /// Throws when the input ended without a header.
  void finish() const;

 private:
  void check_header_kind(std::string_view line, std::size_t line_no, std::size_t column) const;
  std::string source_;
  Header header_;
  bool have_header_ = false;
};

/// Size limits of the inputs (bytes): far above any real file of the kind, low enough that a
/// wrong file (a disk image, /dev/zero) is refused before it is read. A procedure of 100,000
/// steps with 8 triads is ~25 MB; a calibration JSON of one is ~60 MB.
constexpr std::uintmax_t kMaxProcedureBytes = std::uintmax_t{256} << 20;
constexpr std::uintmax_t kMaxCalibrationBytes = std::uintmax_t{256} << 20;
/// Sensor logs read whole (survey and tracking recordings): ~1 GiB of text in memory at most.
constexpr std::uintmax_t kMaxSensorLogBytes = std::uintmax_t{1} << 30;
/// Streamed logs (segment): constant memory, so only the disk limits them (1 TiB).
constexpr std::uintmax_t kMaxStreamedBytes = std::uintmax_t{1} << 40;
/// Longest line of a CSV input (bytes); 100 triads of full-precision numbers take ~6 KB.
constexpr std::size_t kMaxLineBytes = 64 * 1024;
/// Longest piece of a field echoed in an error message (characters).
constexpr std::size_t kMaxEchoed = kMaxEchoedChars;

/// `text` cut to kMaxEchoed characters for an error message, with its length where cut.
std::string excerpt(std::string_view text);

/// Throws InputError (line 0) unless `path` is a regular file of at most `max_bytes`: a
/// directory, device, pipe or socket is refused before anything is read.
void check_regular_file(const std::filesystem::path& path, std::uintmax_t max_bytes);

/// Streams a file's rows with the rules of LineParser, in constant memory: `on_header` once,
/// then `on_row` per data row (its views valid during the call) with the bytes read so far.
/// Lines longer than kMaxLineBytes are refused.
/// `stop`, where given, is polled every few thousand lines (Interrupted when set).
void stream_rows(const std::filesystem::path& path, const std::function<void(const Header&)>& on_header,
                 const std::function<void(const Row&, std::uint64_t bytes_read)>& on_row,
                 std::uintmax_t max_bytes = kMaxStreamedBytes, const std::atomic<bool>* stop = nullptr);

/// Reads `path` line by line, at most `max_lines` lines of at most kMaxLineBytes each, after
/// check_regular_file: `on_line` gets each line (without '\n') and its number and returns
/// false to stop. The sniffing of a file's kind reads no further than this.
void read_lines(const std::filesystem::path& path, std::uintmax_t max_bytes, std::size_t max_lines,
                const std::function<bool(std::string_view line, std::size_t line_no)>& on_line);

/// Splits CSV text: a UTF-8 BOM and `\r\n` are accepted, lines starting with '#' and blank
/// lines are skipped, the first other line is the header. Every row must have as many fields
/// as the header. Rejects binary data (NUL or control bytes). Throws InputError. The views in
/// the rows point into `text`, which must outlive the table.
Table parse(std::string_view text, const std::string& source);

/// Splits CSV text into its rows as they are, with the line rules of LineParser (a BOM, `\r\n`,
/// control bytes, the line length) but no header and no field count: a spreadsheet's sheet
/// saved as CSV (a block of key/value cells beside a table, its rows of different lengths).
/// Blank lines are skipped; '#' starts no comment here. Views point into `text`.
std::vector<Row> parse_rows(std::string_view text, const std::string& source);

/// Parses a finite floating-point number that fills the whole field (fast_float).
double parse_number(std::string_view field, const std::string& source, std::size_t line,
                    std::size_t column, const char* what);

/// Parses a `temperature_c` field (°C): a number within kMin/kMaxPlausibleTemperatureC
/// (core/thermal.hpp), else InputError naming the limits.
double parse_temperature(std::string_view field, const std::string& source, std::size_t line, std::size_t column);

/// A measured depth beyond this is no bore's (m): ten times the longest well drilled.
inline constexpr double kMaxMd_m = 100e3;
/// An `md_m` cell: a number within 0 … kMaxMd_m (m); InputError at the cell otherwise.
double parse_md(std::string_view field, const std::string& source, std::size_t line, std::size_t column);

/// Reads a whole regular file of at most `max_bytes`; throws InputError (line 0) when it is
/// not one or cannot be read, Interrupted when `stop` is set (polled every MiB).
std::string read_text(const std::filesystem::path& path, std::uintmax_t max_bytes,
                      const std::atomic<bool>* stop = nullptr);
/// read_text for a CSV file: a line longer than kMaxLineBytes is refused (InputError at its
/// line) as soon as it is read, before the rest of the file is.
std::string read_csv_text(const std::filesystem::path& path, std::uintmax_t max_bytes,
                          const std::atomic<bool>* stop = nullptr);

std::string lower(std::string_view s);

/// A field's text with a quoted field's doubled quotes made single (`q""x` → `q"x`; the views
/// of split keep them doubled).
std::string unescape(std::string_view field);

/// The index of the first of `names` (lower case) that the header has; unset for none.
std::optional<std::size_t> find_column(const Header& header, std::initializer_list<const char*> names);
/// find_column, or InputError at the header: "missing column 'the first name'".
std::size_t required_column(const Header& header, std::initializer_list<const char*> names, const std::string& source);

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
