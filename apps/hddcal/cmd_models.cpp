// hddcal models [NAME -o MODEL.csv]: the tool models shipped by name (`--model NAME`); with a
// name and -o, that model's table written in the OWSG layout (the errata said in its rows).
#include <fmt/format.h>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/io/error_model_reader.hpp"

namespace hddcal::cli {

Action add_models(CLI::App& app) {
  struct Args {
    std::string name, output;
  };
  auto a = std::make_shared<Args>();
  app.add_option("name", a->name, "a shipped model, to write with -o");
  app.add_option("-o,--output", a->output, "write NAME's table (OWSG CSV layout) here");
  return [a]() {
    if (!a->output.empty() || !a->name.empty()) {
      if (a->output.empty() || a->name.empty()) throw ArgumentError("models: give both a NAME and -o FILE.csv to write a model");
      check_outputs({}, {a->output});
      const ErrorModel m = builtin_error_model(a->name);
      write_outputs({{a->output, error_model_to_csv(m)}});
      for (const auto& t : m.terms)
        if (!t.erratum.empty()) fmt::print("{}: {}\n", t.code, t.erratum);
      fmt::print("{}: {} terms written to {}\n", m.info.name, m.terms.size(), a->output);
      return 0;
    }
    fmt::print("{:<18} {:<8} {:>5} {:>5}  {}\n", "name", "prefix", "rev", "terms", "application");
    for (const auto& m : builtin_error_models())
      fmt::print("{:<18} {:<8} {:>5} {:>5}  {}\n", m.name, m.prefix.empty() ? "-" : m.prefix,
                 m.revision ? fmt::format("{:g}", *m.revision) : std::string("-"), m.terms, m.application);
    return 0;
  };
}

}  // namespace hddcal::cli
