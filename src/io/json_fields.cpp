// The JSON fields' reader (json_fields.hpp): its checks that are more than a line.
#include "io/json_fields.hpp"

#include <algorithm>
#include <vector>

#include "io/csv.hpp"

namespace hddcal::detail {
namespace {

/// The edit distance (insertions, deletions, substitutions; case ignored) between two keys.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const auto low = [](char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c); };
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (low(a[i - 1]) == low(b[j - 1]) ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

void JsonFields::only_keys(const nlohmann::json& object, const std::string& path,
                           std::initializer_list<std::string_view> known) const {
  if (!object.is_object()) return;
  for (const auto& [key, value] : object.items()) {
    if (std::find(known.begin(), known.end(), key) != known.end()) continue;
    // The nearest known key, where it is near: within a third of the longer name's letters
    // (at least 2), or the one a key with the same letters in another case or plural names.
    std::string_view best;
    std::size_t best_d = std::string::npos;
    for (const auto k : known) {
      const std::size_t d = edit_distance(key, k);
      if (d < best_d) best_d = d, best = k;
    }
    const std::size_t near = std::max<std::size_t>(2, std::max(key.size(), best.size()) / 3);
    const std::string hint = best_d <= near ? fmt::format("; did you mean `{}`?", best) : "";
    std::string all;
    for (const auto k : known) all += (all.empty() ? "" : ", ") + std::string(k);
    throw error(join(path, csv::excerpt(key)), fmt::format("an unknown key{} (known: {})", hint, all));
  }
}

std::string JsonFields::file_name(const nlohmann::json& v, const std::string& path) const {
  const std::string t = text(v, path);
  if (std::any_of(t.begin(), t.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }))
    throw error(path, "a file name with a control character (a NUL, a line break, …)");
  return t;
}

}  // namespace hddcal::detail
