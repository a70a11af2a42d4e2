#include "io/csv.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <map>
#include <optional>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/thermal.hpp"

namespace hddcal::csv {
namespace {

std::string_view trim(std::string_view s, std::size_t& offset) {
  std::size_t b = 0;
  while (b < s.size() && (s[b] == ' ' || s[b] == '\t')) ++b;
  std::size_t e = s.size();
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
  offset += b;
  return s.substr(b, e - b);
}

// Splits one line at commas. A field may be double-quoted (RFC 4180); its quotes may enclose
// commas (the OWSG error-model tables' formulas), and a doubled quote inside stays doubled in
// the view. Returns the 1-based column of an unterminated quote, 0 when the line is whole.
std::size_t split(std::string_view line, std::vector<std::string_view>& fields,
                  std::vector<std::size_t>& positions) {
  fields.clear();
  positions.clear();
  std::size_t start = 0;
  while (true) {
    std::size_t lead = start;
    while (lead < line.size() && (line[lead] == ' ' || line[lead] == '\t')) ++lead;
    std::size_t end;
    if (lead < line.size() && line[lead] == '"') {
      std::size_t close = lead + 1;
      while (true) {
        close = line.find('"', close);
        if (close == std::string_view::npos) return lead + 1;
        if (close + 1 < line.size() && line[close + 1] == '"') {
          close += 2;
          continue;
        }
        break;
      }
      end = line.find(',', close);
    } else {
      end = line.find(',', start);
    }
    if (end == std::string_view::npos) end = line.size();
    std::size_t offset = start;
    std::string_view f = trim(line.substr(start, end - start), offset);
    if (f.size() >= 2 && f.front() == '"' && f.back() == '"') {
      f = f.substr(1, f.size() - 2);
      ++offset;
    }
    fields.push_back(f);
    positions.push_back(offset + 1);
    if (end == line.size()) break;
    start = end + 1;
  }
  return 0;
}

}  // namespace

std::string excerpt(std::string_view text) { return hddcal::excerpt(text, kMaxEchoed); }

void check_regular_file(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw InputError(path.string(), 0, 0, fmt::format("cannot read: {}", ec ? ec.message() : "no such file"));
  if (std::filesystem::is_directory(status)) throw InputError(path.string(), 0, 0, "cannot read: is a directory");
  if (!std::filesystem::is_regular_file(status))
    throw InputError(path.string(), 0, 0, "cannot read: not a regular file (a device, pipe or socket)");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw InputError(path.string(), 0, 0,
                     fmt::format("the file has {} bytes, more than the {} MiB this kind of input may have", size,
                                 max_bytes >> 20));
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::optional<std::size_t> find_column(const Header& h, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (std::size_t i = 0; i < h.names.size(); ++i)
      if (h.names[i] == n) return i;
  return std::nullopt;
}

std::size_t required_column(const Header& header, std::initializer_list<const char*> names, const std::string& source) {
  if (auto c = find_column(header, names)) return *c;
  throw InputError(source, header.line, 1, fmt::format("missing column '{}'", *names.begin()));
}

std::string unescape(std::string_view f) {
  std::string out;
  out.reserve(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    out += f[i];
    if (f[i] == '"' && i + 1 < f.size() && f[i + 1] == '"') ++i;
  }
  return out;
}

LineParser::LineParser(std::string source) : source_(std::move(source)) {}

/// A header line that is not a CSV header of ours says what the file likely is: JSON (a
/// calibration, a truth) where a table is expected, or a table separated by ';' (a spreadsheet
/// saved with a decimal-comma locale).
void LineParser::check_header_kind(std::string_view line, std::size_t line_no, std::size_t column) const {
  if (line.front() == '{' || line.front() == '[')
    throw InputError(source_, line_no, column,
                     "this is a JSON file (a calibration, a truth or a reference?), not the CSV table expected here");
  if (line.find(',') == std::string_view::npos && line.find(';') != std::string_view::npos)
    throw InputError(source_, line_no, column + line.find(';'),
                     "the fields are separated by ';' (a spreadsheet saved with a decimal-comma locale?): hddcal reads "
                     "',' between fields and '.' in numbers");
}

namespace {
/// A line as every reader takes it: its length limited, a BOM on line 1 and a trailing '\r'
/// removed, control bytes refused.
std::string_view checked_line(std::string_view line, std::size_t line_no, const std::string& source) {
  if (line.size() > kMaxLineBytes + 1)  // + 1: a '\r' before the '\n'
    throw InputError(source, line_no, 0, fmt::format("a line longer than {} bytes", kMaxLineBytes));
  if (line_no == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  for (std::size_t c = 0; c < line.size(); ++c) {
    const auto b = static_cast<unsigned char>(line[c]);
    if ((b < 0x20 && b != '\t') || b == 0x7F)
      throw InputError(source, line_no, c + 1, fmt::format("not a text CSV file: control byte 0x{:02X}", b));
  }
  return line;
}
}  // namespace

bool LineParser::feed(std::string_view line, std::size_t line_no, Row& row) {
  line = checked_line(line, line_no, source_);
  std::size_t first = 0;
  while (first < line.size() && (line[first] == ' ' || line[first] == '\t')) ++first;
  if (first == line.size() || line[first] == '#') return false;
  if (const std::size_t open = split(line, row.fields, row.positions))
    throw InputError(source_, line_no, open, "a quoted field is not closed on its line");
  row.line = line_no;
  if (!have_header_) {
    check_header_kind(line.substr(first), line_no, first + 1);
    have_header_ = true;
    header_.line = line_no;
    for (std::size_t i = 0; i < row.fields.size(); ++i) {
      if (row.fields[i].empty()) throw InputError(source_, line_no, row.positions[i], "empty column name in the header");
      header_.names.emplace_back(lower(row.fields[i]));
      header_.positions.push_back(row.positions[i]);
      for (std::size_t j = 0; j < i; ++j)
        if (header_.names[j] == header_.names[i])
          throw InputError(source_, line_no, row.positions[i], fmt::format("duplicate column '{}'", excerpt(header_.names[i])));
    }
    return false;
  }
  if (row.fields.size() != header_.names.size()) {
    const std::size_t col = row.fields.size() > header_.names.size() ? row.positions[header_.names.size()] : line.size() + 1;
    throw InputError(source_, line_no, col,
                     fmt::format("expected {} fields as in the header, found {}", header_.names.size(), row.fields.size()));
  }
  return true;
}

void LineParser::finish() const {
  if (!have_header_) throw InputError(source_, 1, 1, "the file is empty: no header row");
}

Table parse(std::string_view text, const std::string& source) {
  LineParser parser(source);
  Table table;
  std::size_t line_no = 0, pos = 0;
  Row row;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    if (parser.feed(text.substr(pos, nl - pos), ++line_no, row)) table.rows.push_back(row);
    pos = nl + 1;
  }
  parser.finish();
  table.header = parser.header();
  return table;
}

std::vector<Row> parse_rows(std::string_view text, const std::string& source) {
  std::vector<Row> rows;
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view line = checked_line(text.substr(pos, nl - pos), ++line_no, source);
    pos = nl + 1;
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    Row row;
    if (const std::size_t open = split(line, row.fields, row.positions))
      throw InputError(source, line_no, open, "a quoted field is not closed on its line");
    row.line = line_no;
    rows.push_back(std::move(row));
  }
  return rows;
}

namespace {

/// How often the readers poll their stop flag: every this many lines, and every MiB read whole.
constexpr std::size_t kStopPollLines = 4096;
constexpr std::size_t kReadChunkBytes = std::size_t{1} << 20;

void poll(const std::atomic<bool>* stop) {
  if (stop && stop->load(std::memory_order_relaxed)) throw Interrupted();
}

/// A bounded line reader: lines of at most kMaxLineBytes, their length from the stream's
/// count (a NUL byte inside stays in the line, for the parser to refuse).
class BoundedLines {
 public:
  BoundedLines(const std::filesystem::path& path, std::uintmax_t max_bytes) : source_(path.string()) {
    check_regular_file(path, max_bytes);
    in_.open(path, std::ios::binary);
    if (!in_) throw InputError(source_, 0, 0, fmt::format("cannot open: {}", std::strerror(errno)));
    in_.rdbuf()->pubsetbuf(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  }
  /// The next line, or false at the end.
  bool next(std::string_view& line) {
    if (!in_.getline(line_.data(), static_cast<std::streamsize>(line_.size())) && in_.gcount() == 0) {
      if (in_.bad()) throw InputError(source_, line_no_, 0, "read error");
      return false;
    }
    ++line_no_;
    if (in_.fail() && !in_.eof())
      throw InputError(source_, line_no_, 0, fmt::format("a line longer than {} bytes", kMaxLineBytes));
    auto n = static_cast<std::size_t>(in_.gcount());
    bytes_ += n;
    if (!in_.eof() && n > 0) --n;  // the '\n' extracted
    line = std::string_view(line_.data(), n);
    return true;
  }
  std::size_t line_no() const { return line_no_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  std::string source_;
  std::ifstream in_;
  std::vector<char> buffer_ = std::vector<char>(std::size_t{1} << 20);
  std::vector<char> line_ = std::vector<char>(kMaxLineBytes + 2);
  std::size_t line_no_ = 0;
  std::uint64_t bytes_ = 0;
};

}  // namespace

void read_lines(const std::filesystem::path& path, std::uintmax_t max_bytes, std::size_t max_lines,
                const std::function<bool(std::string_view, std::size_t)>& on_line) {
  BoundedLines lines(path, max_bytes);
  std::string_view line;
  while (lines.line_no() < max_lines && lines.next(line))
    if (!on_line(line, lines.line_no())) return;
}

void stream_rows(const std::filesystem::path& path, const std::function<void(const Header&)>& on_header,
                 const std::function<void(const Row&, std::uint64_t bytes_read)>& on_row, std::uintmax_t max_bytes,
                 const std::atomic<bool>* stop) {
  BoundedLines lines(path, max_bytes);
  LineParser parser(path.string());
  bool header_seen = false;
  Row row;
  std::string_view line;
  while (lines.next(line)) {
    if (lines.line_no() % kStopPollLines == 0) poll(stop);
    if (parser.feed(line, lines.line_no(), row)) {
      on_row(row, lines.bytes());
    } else if (!header_seen && parser.has_header()) {
      header_seen = true;
      on_header(parser.header());
    }
  }
  parser.finish();
}

std::vector<TriadColumns> find_triads(const Header& header, const std::string& source,
                                      const std::string& family) {
  // "acc_x" → ("acc", 0); "mag12_z" → ("mag12", 2) for the family "mag".
  std::map<std::pair<int, std::string>, std::array<std::optional<std::size_t>, 3>> found;
  for (std::size_t c = 0; c < header.names.size(); ++c) {
    const std::string& name = header.names[c];
    if (name.size() < family.size() + 2 || name[name.size() - 2] != '_') continue;
    const char axis = name.back();
    if (axis < 'x' || axis > 'z') continue;
    const std::string prefix = name.substr(0, name.size() - 2);
    if (!prefix.starts_with(family)) continue;
    const std::string digits = prefix.substr(family.size());
    if (family == "acc" ? !digits.empty()
                        : digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    if (digits.size() > 4)
      throw InputError(source, header.line, header.positions[c],
                       fmt::format("column '{}': a triad number has at most 4 digits", excerpt(name)));
    found[{digits.empty() ? 0 : std::stoi(digits), prefix}][static_cast<std::size_t>(axis - 'x')] = c;
  }
  std::vector<TriadColumns> out;
  for (const auto& [key, cols] : found) {
    TriadColumns t{key.second, {0, 0, 0}};
    for (std::size_t a = 0; a < 3; ++a) {
      if (!cols[a]) {
        std::size_t at = 0;
        for (const auto& c : cols)
          if (c) at = *c;
        throw InputError(source, header.line, header.positions[at],
                         fmt::format("missing column '{}_{}'", key.second, char('x' + a)));
      }
      t.col[a] = *cols[a];
    }
    out.push_back(t);
  }
  return out;
}

std::vector<UnitTriad> find_unit_triads(const Header& header, const std::string& source) {
  const auto acc = find_triads(header, source, "acc");
  if (acc.empty()) throw InputError(source, header.line, 1, "missing columns 'acc_x', 'acc_y', 'acc_z'");
  const auto mags = find_triads(header, source, "mag");
  if (mags.empty())
    throw InputError(source, header.line, 1, "missing magnetometer columns ('mag1_x', 'mag1_y', 'mag1_z')");
  std::vector<UnitTriad> out;
  for (const auto& t : acc) out.push_back({Triad{t.name, TriadKind::Accelerometer}, t});
  for (const auto& t : mags) out.push_back({Triad{t.name, TriadKind::Magnetometer}, t});
  return out;
}

double parse_number(std::string_view field, const std::string& source, std::size_t line,
                    std::size_t column, const char* what) {
  double v = 0.0;
  const char* b = field.data();
  const char* e = b + field.size();
  if (b != e && *b == '+') ++b;  // fast_float, like from_chars, refuses a leading '+'
  const auto r = fast_float::from_chars(b, e, v);
  if (field.empty() || r.ec != std::errc() || r.ptr != e)
    throw InputError(source, line, column,
                     fmt::format("{}: '{}' is not a number", what, excerpt(field)));
  if (!std::isfinite(v))
    throw InputError(source, line, column,
                     fmt::format("{}: '{}' is not a finite number", what, excerpt(field)));
  return v;
}

double parse_temperature(std::string_view field, const std::string& source, std::size_t line, std::size_t column) {
  const double t = parse_number(field, source, line, column, "temperature_c");
  if (!(t >= kMinPlausibleTemperatureC && t <= kMaxPlausibleTemperatureC))
    throw InputError(source, line, column,
                     fmt::format("temperature_c {:g} °C is outside {:g} … {:g} °C (°F or K given?)", t,
                                 kMinPlausibleTemperatureC, kMaxPlausibleTemperatureC));
  return t;
}

double parse_md(std::string_view field, const std::string& source, std::size_t line, std::size_t column) {
  const double md = parse_number(field, source, line, column, "md_m");
  if (!(md >= 0 && md <= kMaxMd_m))
    throw InputError(source, line, column, fmt::format("md_m {} lies outside 0 to 100 km", excerpt(field)));
  return md;
}

namespace {

/// Reads a whole file in chunks; `on_chunk(text, from)` sees each new chunk (from: its start).
std::string read_chunked(const std::filesystem::path& path, std::uintmax_t max_bytes, const std::atomic<bool>* stop,
                         const std::function<void(const std::string&, std::size_t)>& on_chunk) {
  check_regular_file(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, 0, fmt::format("cannot read: {}", std::strerror(errno)));
  // In chunks into one string (no second copy), at most max_bytes + 1 even if the file grows.
  std::string text;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) text.reserve(static_cast<std::size_t>(std::min<std::uintmax_t>(size, max_bytes)) + kReadChunkBytes);
  std::size_t have = 0;
  while (in) {
    poll(stop);
    text.resize(have + kReadChunkBytes);
    in.read(text.data() + have, static_cast<std::streamsize>(kReadChunkBytes));
    const std::size_t from = have;
    have += static_cast<std::size_t>(in.gcount());
    text.resize(have);
    if (have > max_bytes)
      throw InputError(path.string(), 0, 0,
                       fmt::format("the file has more than the {} MiB this kind of input may have", max_bytes >> 20));
    if (on_chunk) on_chunk(text, from);
  }
  if (in.bad()) throw InputError(path.string(), 0, 0, "cannot read: I/O error");
  return text;
}

}  // namespace

std::string read_text(const std::filesystem::path& path, std::uintmax_t max_bytes, const std::atomic<bool>* stop) {
  return read_chunked(path, max_bytes, stop, {});
}

std::string read_csv_text(const std::filesystem::path& path, std::uintmax_t max_bytes, const std::atomic<bool>* stop) {
  std::size_t line_start = 0, line_no = 1;
  return read_chunked(path, max_bytes, stop, [&](const std::string& text, std::size_t from) {
    for (std::size_t i = from; i < text.size(); ++i) {
      const std::size_t nl = text.find('\n', i);
      const std::size_t end = nl == std::string::npos ? text.size() : nl;
      if (end - line_start > kMaxLineBytes + 1)
        throw InputError(path.string(), line_no, 0, fmt::format("a line longer than {} bytes", kMaxLineBytes));
      if (nl == std::string::npos) break;
      line_start = nl + 1, ++line_no, i = nl;
    }
  });
}

}  // namespace hddcal::csv
