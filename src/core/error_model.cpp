#include "hddcal/core/error_model.hpp"

#include "enum_names.hpp"

namespace hddcal {

namespace {
constexpr detail::EnumNames<Propagation, 4> kPropagationNames{{{Propagation::Random, "R"},
                                                               {Propagation::Systematic, "S"},
                                                               {Propagation::PerWell, "W"},
                                                               {Propagation::Global, "G"}}};
}  // namespace

const char* to_string(Propagation p) { return detail::enum_name(kPropagationNames, p); }

const std::vector<std::string>& error_model_variables() {
  static const std::vector<std::string> names{"inc", "azt", "azm", "az", "dip", "bfield", "gfield",
                                              "md", "tvd", "incprev", "azprev", "mdprev", "lat", "tortuosity"};
  return names;
}

}  // namespace hddcal
