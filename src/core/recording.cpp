#include "hddcal/core/recording.hpp"

#include <algorithm>
#include <cctype>
#include <string>
#include <tuple>

#include "core/enum_names.hpp"
#include "hddcal/core/errors.hpp"

namespace hddcal {

namespace {
constexpr detail::EnumNames<StepKind, 3> kStepKinds{
    {{StepKind::Roll, "roll"}, {StepKind::Azimuth, "azimuth"}, {StepKind::Static, "static"}}};
}  // namespace

const char* to_string(StepKind r) { return detail::enum_name(kStepKinds, r); }

std::optional<StepKind> step_kind_from_string(std::string_view text) {
  std::string lower(text);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return detail::enum_from_name(kStepKinds, lower);
}

const char* to_string(TriadKind k) {
  return k == TriadKind::Accelerometer ? "accelerometer" : "magnetometer";
}

void set_start_utc(Recording& recording, double start_utc_s) {
  bool any = false;
  for (Step& s : recording.steps)
    if (s.time_s) {
      any = true;
      if (!s.time_utc_s) s.time_utc_s = start_utc_s + *s.time_s;
    }
  if (!any) throw ArgumentError(recording.source + ": a start time was given, but no step has a time_s column to place");
}

std::size_t Recording::accelerometer() const {
  for (std::size_t k = 0; k < triads.size(); ++k)
    if (triads[k].kind == TriadKind::Accelerometer) return k;
  throw ArgumentError("the recording has no accelerometer");
}

std::vector<std::size_t> Recording::magnetometers() const {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < triads.size(); ++k)
    if (triads[k].kind == TriadKind::Magnetometer) out.push_back(k);
  return out;
}

std::vector<std::size_t> Recording::steps_of(StepKind r) const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < steps.size(); ++i)
    if (steps[i].rotation == r) out.push_back(i);
  return out;
}

void Recording::sort_steps() {
  std::stable_sort(steps.begin(), steps.end(), [](const Step& a, const Step& b) {
    return std::tie(a.rotation, a.group, a.index) < std::tie(b.rotation, b.group, b.index);
  });
}

}  // namespace hddcal
