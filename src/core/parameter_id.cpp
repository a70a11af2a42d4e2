#include "hddcal/core/parameter_id.hpp"

#include <array>
#include <string>

#include "core/enum_names.hpp"
#include "hddcal/core/nonlinearity.hpp"
#include "hddcal/core/rotation.hpp"

namespace hddcal {
namespace {
constexpr detail::EnumNames<Quantity, 11> kQuantities{{{Quantity::Misalignment, "misalignment"},
                                                      {Quantity::Offset, "offset"},
                                                      {Quantity::Scalar, "scalar"},
                                                      {Quantity::Field, "field"},
                                                      {Quantity::Pointing, "pointing"},
                                                      {Quantity::TurnStart, "start"},
                                                      {Quantity::TurntableTilt, "tilt"},
                                                      {Quantity::StepAngle, "angle"},
                                                      {Quantity::StepOrientation, "orientation"},
                                                      {Quantity::Nonlinearity, "non-linearity"},
                                                      {Quantity::StaticOffset, "static offset"}}};
}  // namespace

const char* to_string(Quantity q) { return detail::enum_name(kQuantities, q); }

std::string component_name(Quantity q, int c) {
  static const std::array<const char*, 3> angles{"azimuth", "pitch", "roll"}, abc{"a", "b", "c"};
  const auto& xyz = kAxisNames;
  static const std::array<const char*, 2> pointing{"pitch", "azimuth"}, start{"pitch", "azimuth"};
  const auto i = static_cast<std::size_t>(c);
  switch (q) {
    case Quantity::Misalignment: return angles.at(i);
    case Quantity::Offset:
    case Quantity::StaticOffset:
    case Quantity::Field: return xyz.at(i);
    case Quantity::Scalar: return std::string("k").append(std::to_string(c));
    case Quantity::Pointing: return pointing.at(i);
    case Quantity::TurnStart: return start.at(i);
    case Quantity::TurntableTilt: return xyz.at(i);
    case Quantity::StepAngle: return "angle";
    case Quantity::StepOrientation: return abc.at(i);
    case Quantity::Nonlinearity:
      if (c >= cross_index(0)) return std::string(xyz.at(static_cast<std::size_t>(c - cross_index(0)))) + " cross-coupling";
      return std::string(xyz.at(static_cast<std::size_t>(c / kNonlinearTermsPerAxis))) + " P" +
             std::to_string(c % kNonlinearTermsPerAxis + 2);
  }
  return "?";
}

}  // namespace hddcal
