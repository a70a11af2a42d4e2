// Private: the checks of hddcal/io/plausibility.hpp with the errors of formats.md.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hddcal/core/recording.hpp"
#include "hddcal/io/plausibility.hpp"
#include "io/csv.hpp"

namespace hddcal::detail {

/// Throws InputError at the reading's largest component when |reading| is outside what a
/// triad of `kind` (or a coil triad, `coil`) can read.
void check_reading(const Eigen::Vector3d& reading, TriadKind kind, bool coil, const std::string& name,
                   const csv::Row& row, const csv::TriadColumns& columns, const std::string& source,
                   const ReadOptions& options);

/// Throws InputError at the first row's column of the triad whose median magnitude is outside
/// its unit's range, with a hint at the unit it looks like. `readings[k]`: every reading of
/// triad k.
void check_units(const std::vector<csv::UnitTriad>& triads, const std::vector<std::vector<Eigen::Vector3d>>& readings,
                 const csv::Row& first, const std::string& source, const ReadOptions& options);

}  // namespace hddcal::detail
