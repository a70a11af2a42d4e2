#include "hddcal/io/procedure_writer.hpp"

#include <fmt/format.h>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/io/csv_field.hpp"

namespace hddcal {

std::string recording_to_csv(const Recording& rec) {
  std::string out = "rotation";
  bool groups = false;
  bool temperatures = false, times = false;
  for (const auto& s : rec.steps)
    groups |= !s.group.empty(), temperatures |= s.temperature_c.has_value(), times |= s.time_utc_s.has_value();
  if (groups) out += ",group";
  out += ",step,angle_deg";
  if (times) out += ",time_utc";
  if (temperatures) out += ",temperature_c";
  for (const auto& t : rec.triads) out += fmt::format(",{0}_x,{0}_y,{0}_z", t.name);
  out += '\n';
  for (const auto& s : rec.steps) {
    out += to_string(s.rotation);
    if (groups) {
      out += ',';
      out += csv_field(s.group);
    }
    out += fmt::format(",{},", s.index);
    if (s.nominal_deg) out += fmt::format("{}", *s.nominal_deg);
    if (times) out.append(1, ',').append(s.time_utc_s ? format_iso_utc(*s.time_utc_s) : std::string());
    if (temperatures) out += s.temperature_c ? fmt::format(",{:.2f}", *s.temperature_c) : std::string(",");
    for (const auto& m : s.readings) out += fmt::format(",{:.6f},{:.6f},{:.6f}", m[0], m[1], m[2]);
    out += '\n';
  }
  return out;
}

}  // namespace hddcal
