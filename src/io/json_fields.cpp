// The JSON fields' reader (json_fields.hpp): its checks that are more than a line.
#include "io/json_fields.hpp"

#include <algorithm>
#include <vector>

#include "hddcal/core/edit_distance.hpp"
#include "io/csv.hpp"

namespace hddcal::detail {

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
