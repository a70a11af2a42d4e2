#include "io/plausibility.hpp"

#include <fmt/format.h>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/statistics.hpp"

namespace hddcal::detail {

void check_reading(const Eigen::Vector3d& m, TriadKind kind, bool coil, const std::string& name, const csv::Row& row,
                   const csv::TriadColumns& columns, const std::string& source, const ReadOptions& o) {
  const double norm = m.stableNorm();  // no overflow to inf for absurd values
  double lo = 0.0, hi = 0.0;
  const char* what = "";
  if (coil) hi = o.max_coil_reading_nT, what = "a coil-field reading";
  else if (kind == TriadKind::Accelerometer)
    lo = o.min_acc_reading_mg, hi = o.max_acc_reading_mg, what = "an accelerometer at rest";
  else hi = o.max_mag_reading_nT, what = "a magnetometer in the Earth's field";
  if (norm >= lo && norm <= hi) return;
  Eigen::Index axis = 0;
  m.cwiseAbs().maxCoeff(&axis);
  const std::size_t col = columns.col[axis];
  throw InputError(source, row.line, row.positions[col],
                   fmt::format("{} reading |{}| = {:.4g} {} is outside the {} to {} {} of {} (value '{}')", name, name,
                               norm, kind == TriadKind::Accelerometer && !coil ? "mg" : "nT", lo, hi,
                               kind == TriadKind::Accelerometer && !coil ? "mg" : "nT", what,
                               csv::excerpt(row.fields[col])));
}

void check_units(const std::vector<csv::UnitTriad>& triads, const std::vector<std::vector<Eigen::Vector3d>>& readings,
                 const csv::Row& first, const std::string& source, const ReadOptions& options) {
  for (std::size_t k = 0; k < triads.size(); ++k) {
    std::vector<double> norms;
    for (const auto& m : readings[k]) norms.push_back(m.norm());
    const double med = median(norms);
    const bool acc = triads[k].triad.kind == TriadKind::Accelerometer;
    const double lo = acc ? options.min_gravity_mg : options.min_field_nT;
    const double hi = acc ? options.max_gravity_mg : options.max_field_nT;
    if (med >= lo && med <= hi) continue;
    std::string hint;
    if (acc && med > 0.5 && med < 2.0) hint = "; it looks like g";
    else if (acc && med > 5 && med < 20) hint = "; it looks like m/s²";
    else if (!acc && med > 10 && med < 100) hint = "; it looks like µT";
    else if (!acc && med > 0.1 && med < 1.0) hint = "; it looks like G";
    throw InputError(source, first.line, first.positions[triads[k].columns.col[0]],
                     fmt::format("{} '{}' readings have a median magnitude of {:.4g}, expected {} to {} {}{}",
                                 acc ? "accelerometer" : "magnetometer", triads[k].triad.name, med, lo, hi,
                                 triads[k].triad.unit(), hint));
  }
}

}  // namespace hddcal::detail
