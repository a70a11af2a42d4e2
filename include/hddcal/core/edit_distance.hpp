// The edit distance between two names: how a misspelt key or subcommand finds the one meant.
#pragma once

#include <cstddef>
#include <string_view>

namespace hddcal {

/// The Levenshtein distance (insertions, deletions, substitutions) between `a` and `b`, ASCII
/// letters compared without case.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace hddcal
