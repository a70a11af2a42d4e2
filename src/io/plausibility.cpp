#include "io/plausibility.hpp"

#include <fmt/format.h>

#include <cmath>

#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/statistics.hpp"

namespace hddcal::detail {

void check_reading(const Eigen::Vector3d& m, TriadKind kind, bool coil, const std::string& name, const csv::Row& row,
                   const csv::TriadColumns& columns, const std::string& source, const ReadOptions& o) {
  const std::string why = implausible_reading(m, kind, coil, o);
  if (why.empty()) return;
  Eigen::Index axis = 0;
  m.cwiseAbs().maxCoeff(&axis);
  const std::size_t col = columns.col[axis];
  throw InputError(source, row.line, row.positions[col],
                   fmt::format("{} reading |{}| = {} (value '{}')", name, name, why, csv::excerpt(row.fields[col])));
}

void check_moment(const Eigen::Vector3d& m, const csv::Row& row, const std::size_t* cols, const std::string& source,
                  const ReadOptions& o) {
  const double norm = m.stableNorm();
  if (norm > 0 && norm <= o.max_coil_moment_Am2) return;
  Eigen::Index axis = 0;
  m.cwiseAbs().maxCoeff(&axis);
  const std::size_t col = cols[axis];
  throw InputError(source, row.line, row.positions[col],
                   fmt::format("a coil moment |m| = {:.4g} A·m² is outside (0, {:g}] A·m² (value '{}')", norm,
                               o.max_coil_moment_Am2, csv::excerpt(row.fields[col])));
}

void check_identifier(std::string_view field, const csv::Row& row, std::size_t col, const std::string& name,
                      const std::string& source) {
  const std::string l = csv::lower(field);
  std::string_view v = l;
  if (!v.empty() && (v.front() == '+' || v.front() == '-')) v.remove_prefix(1);
  if (v == "nan" || v == "inf" || v == "infinity" || v.starts_with("nan("))
    throw InputError(source, row.line, row.positions[col],
                     fmt::format("{} '{}' is not a finite number: an identifier must name its row", name,
                                 csv::excerpt(field)));
}

void check_median(double med, const Triad& triad, std::size_t line, std::size_t column, const char* what,
                  const std::string& source, const ReadOptions& options) {
  if (const std::string why = implausible_median(med, triad, what, options); !why.empty())
    throw InputError(source, line, column, why);
}

void check_units(const std::vector<csv::UnitTriad>& triads, const std::vector<std::vector<Eigen::Vector3d>>& readings,
                 const csv::Row& first, const std::string& source, const ReadOptions& options) {
  for (std::size_t k = 0; k < triads.size(); ++k) {
    std::vector<double> norms;
    for (const auto& m : readings[k]) norms.push_back(m.norm());
    check_median(median(norms), triads[k].triad, first.line, first.positions[triads[k].columns.col[0]], "readings",
                 source, options);
  }
}

}  // namespace hddcal::detail

namespace hddcal {

std::string implausible_reading(const Eigen::Vector3d& m, TriadKind kind, bool coil, const ReadOptions& o) {
  const double norm = m.stableNorm();  // no overflow to inf for absurd values
  double lo = 0.0, hi = 0.0;
  const char* what = "";
  if (coil) hi = o.max_coil_reading_nT, what = "a coil-field reading";
  else if (kind == TriadKind::Accelerometer)
    lo = o.min_acc_reading_mg, hi = o.max_acc_reading_mg, what = "an accelerometer at rest";
  else hi = o.max_mag_reading_nT, what = "a magnetometer in the Earth's field";
  if (norm >= lo && norm <= hi) return {};
  const char* unit = kind == TriadKind::Accelerometer && !coil ? "mg" : "nT";
  return fmt::format("{:.4g} {} is outside the {} to {} {} of {}", norm, unit, lo, hi, unit, what);
}

std::string implausible_median(double med, const Triad& triad, const char* what, const ReadOptions& options) {
  const bool acc = triad.kind == TriadKind::Accelerometer;
  const double lo = acc ? options.min_gravity_mg : options.min_field_nT;
  const double hi = acc ? options.max_gravity_mg : options.max_field_nT;
  if (med >= lo && med <= hi) return {};
  return fmt::format("{} '{}' {} have a median magnitude of {:.4g}, expected {} to {} {}{}",
                     acc ? "accelerometer" : "magnetometer", triad.name, what, med, lo, hi, triad.unit(),
                     unit_hint(triad.kind, med));
}

std::string unit_hint(TriadKind kind, double v) {
  if (kind == TriadKind::Accelerometer) {
    if (v > 0.5 && v < 2.0) return "; it looks like g";
    if (v > 5 && v < 20) return "; it looks like m/s²";
  } else {
    if (v > 10 && v < 100) return "; it looks like µT";
    if (v > 0.1 && v < 1.0) return "; it looks like G";
  }
  return "";
}

namespace {

void check_reference(double v, TriadKind kind, double lo, double hi, const std::string& what) {
  const bool acc = kind == TriadKind::Accelerometer;
  if (std::isfinite(v) && v >= lo && v <= hi) return;
  const char* unit = acc ? "mg" : "nT";
  throw ArgumentError(fmt::format("{} {} {} is outside {} to {} {}{}", what, csv::excerpt(fmt::format("{:g}", v)), unit,
                                  lo, hi, unit, std::isfinite(v) ? unit_hint(kind, std::abs(v)) : ""));
}

}  // namespace

void check_reference_field(double field_nT, const std::string& what, const ReadOptions& o) {
  check_reference(field_nT, TriadKind::Magnetometer, o.min_field_nT, o.max_field_nT, what);
}

void check_reference_dip(double dip_deg, double field_nT, const std::string& what) {
  if (!(std::abs(dip_deg) <= 90))
    throw ArgumentError(fmt::format("{} {} ° lies outside −90…90° (positive down)", what, csv::excerpt(fmt::format("{:g}", dip_deg))));
  // Where the Earth's field exceeds 45 000 nT its dip is tens of degrees (the field is weakest,
  // 25 000–42 000 nT, along the magnetic equator where the dip is near 0).
  if (dip_deg != 0 && std::abs(dip_deg) <= kPi / 2 && field_nT > kMinFieldOfSteepDip_nT)
    throw ArgumentError(fmt::format("{} {:g}° with a total field of {:g} nT: it looks like radians ({:.2f}°); degrees "
                                    "expected",
                                    what, dip_deg, field_nT, rad2deg(dip_deg)));
}

void check_reference_gravity(double gravity_mg, const std::string& what, const ReadOptions& o) {
  check_reference(gravity_mg, TriadKind::Accelerometer, o.min_gravity_mg, o.max_gravity_mg, what);
}

void check_coil_moment(const Eigen::Vector3d& m, const std::string& what, const ReadOptions& o) {
  const double norm = m.allFinite() ? m.stableNorm() : std::nan("");
  if (norm > 0 && norm <= o.max_coil_moment_Am2) return;
  throw ArgumentError(fmt::format("{} the coil moment's magnitude {:.4g} A·m² is outside (0, {:g}] A·m²", what, norm,
                                  o.max_coil_moment_Am2));
}

void ReadOptions::validate() const {
  auto range = [](double lo, double hi, const char* what) {
    if (!(lo > 0) || !(hi > lo) || !std::isfinite(hi))
      throw ArgumentError(fmt::format("read options: the {} range must be finite, positive and increasing", what));
  };
  range(min_gravity_mg, max_gravity_mg, "median gravity");
  range(min_field_nT, max_field_nT, "median field");
  range(min_acc_reading_mg, max_acc_reading_mg, "accelerometer reading");
  for (double v : {max_mag_reading_nT, max_coil_reading_nT, max_coil_moment_Am2})
    if (!(v > 0) || !std::isfinite(v)) throw ArgumentError("read options: a reading limit must be finite and positive");
}

}  // namespace hddcal
