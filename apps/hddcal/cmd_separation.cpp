// hddcal separation REFERENCE.stations.csv OFFSET.stations.csv [--model MODEL.csv] [--model-offset MODEL.csv]
//                   (--reference REFERENCE.json | --site --date) --tie-on ... --tie-on-offset ...
//                   [--kick-off MD] [--radius M] [--radius-offset M] [--k 3.5] [--surface-margin 0.3] [--sigma-pa 0.5]
//                   -o SEPARATION.csv
#include <fmt/format.h>

#include <algorithm>

#include "commands.hpp"
#include "format.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/io/as_built_csv.hpp"
#include "hddcal/io/bore_stations_csv.hpp"
#include "hddcal/io/csv_field.hpp"
#include "hddcal/io/path_csv.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/navigation/borepath/separation.hpp"
#include "hddcal/output/report.hpp"
#include "site_option.hpp"

namespace hddcal::cli {
namespace {

struct SeparationArgs {
  std::string ref, off, model, model_offset, reference, output, report;
  std::vector<double> tie, tie_offset;
  std::optional<double> kick_off;  ///< the offset is a sidetrack of the reference from this md
  SiteArgs site;
  SeparationOptions o;
  std::vector<double> levels;
  std::vector<std::string> as_built;      ///< NAME=FILE
  std::vector<std::string> paths;         ///< NAME=PATH.csv: a path hddcal wrote
  std::optional<double> as_built_sigma;   ///< m, for files without σ columns
};

/// One offset's rows, named.
struct OffsetRows {
  std::string name;
  bool line = false;  ///< an as-built line (its md along the line, m)
  std::vector<SeparationRow> rows;
  WellArcs reference, offset;  ///< for the page
};
OffsetRows named(std::string name, bool line, WellSeparation w) {
  return {std::move(name), line, std::move(w.rows), std::move(w.reference), std::move(w.offset)};
}

/// NAME=FILE options as (name, file) pairs; ArgumentError for another form.
std::vector<std::pair<std::string, std::string>> named_files(const std::vector<std::string>& given, const char* option) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& nf : given) {
    const auto eq = nf.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == nf.size())
      throw ArgumentError(fmt::format("{}: NAME=FILE, not '{}'", option, excerpt(nf)));
    out.emplace_back(nf.substr(0, eq), nf.substr(eq + 1));
  }
  return out;
}

/// SEPARATION.csv of every offset's rows: md in the wells' depth unit (the reference's), named in
/// md_unit (docs/anticollision.md); an as-built line's md its length along the line (m).
std::string separation_csv(const std::vector<OffsetRows>& offsets, const SiteReference& ref) {
  const char* unit = ref.feet ? "ft" : "m";
  const double to_unit = 1.0 / ref.depth_to_m();
  std::string csv = "offset,kind,md,md_unit,offset_md,offset_md_unit,distance_m,clearance_m,sigma_s_m,separation_factor,level,"
                    "highside_deg,offset_direction\n";
  for (const OffsetRows& o : offsets)
    for (const SeparationRow& r : o.rows)
      csv += fmt::format("{},{},{:.4f},{},{:.4f},{},{:.4f},{:.4f},{:.4f},{:.4f},{},{:.1f},{}\n", csv_field(o.name),
                         r.kind == SeparationRow::Kind::Station ? "station" : "minimum", r.md_m * to_unit, unit,
                         r.offset_md_m * (o.line ? 1.0 : to_unit), o.line ? "m" : unit, r.distance_m, r.clearance_m,
                         r.sigma_s_m, r.separation_factor, to_string(r.level), r.highside_deg, r.direction);
  return csv;
}

/// Per offset its least SF with its level, md, distance, clearance and direction; then the least
/// of all where there are several.
void print_least(const std::vector<OffsetRows>& offsets, const SiteReference& ref) {
  const char* unit = ref.feet ? "ft" : "m";
  const double to_unit = 1.0 / ref.depth_to_m();
  const SeparationRow* least = nullptr;
  std::string least_name;
  for (const OffsetRows& o : offsets) {
    const auto worst = std::min_element(o.rows.begin(), o.rows.end(), [](const SeparationRow& a, const SeparationRow& b) {
      return a.separation_factor < b.separation_factor;
    });
    fmt::print("{}least separation factor {:.3f} ({}) at md {:.2f} {} (the offset's md {:.2f} {}, {:.2f} m apart, clearance "
               "{:.2f} m, {}, σ_S {:.3f} m)\n",
               offsets.size() > 1 ? o.name + ": " : "", worst->separation_factor, to_string(worst->level),
               worst->md_m * to_unit, unit, worst->offset_md_m * (o.line ? 1.0 : to_unit), o.line ? "m" : unit,
               worst->distance_m, worst->clearance_m, worst->direction, worst->sigma_s_m);
    if (!least || worst->separation_factor < least->separation_factor) least = &*worst, least_name = o.name;
  }
  if (offsets.size() > 1)
    fmt::print("least of all: {:.3f} ({}) against {} at md {:.2f} {}\n", least->separation_factor, to_string(least->level),
               least_name, least->md_m * to_unit, unit);
}

/// The page (`--report`): the least SF first, then SF along the bore, the travelling cylinder,
/// plan and section at the closest approach.
std::string separation_page(const std::vector<OffsetRows>& offsets, const SiteReference& ref, const SeparationArgs& x) {
  ReportInput in;
  in.title = "hddcal separation: " + std::filesystem::path(x.ref).filename().string();
  in.generated = "hddcal separation " + std::filesystem::path(x.ref).filename().string();
  ReportSeparation s;
  s.reference_name = std::filesystem::path(x.ref).stem().string();
  s.stop_below = x.o.stop_below, s.caution_below = x.o.caution_below;
  s.depth_unit = ref.feet ? "ft" : "m";
  s.m_to_depth_unit = 1.0 / ref.depth_to_m();
  for (const auto& o : offsets) s.offsets.push_back({o.name, o.rows, o.reference, o.offset});
  in.separation = std::move(s);
  return report_html(in);
}

int run_separation(SeparationArgs x) {
  if (!x.levels.empty()) x.o.stop_below = x.levels[0], x.o.caution_below = x.levels[1];
  x.o.validate();
  if (x.off.empty() && x.as_built.empty() && x.paths.empty())
    throw ArgumentError("give the offset: its stations (with --tie-on-offset), --offset-path NAME=PATH.csv or --as-built "
                        "NAME=FILE");
  if (x.off.empty() != x.tie_offset.empty())
    throw ArgumentError(x.off.empty() ? "--tie-on-offset: only with the offset's stations"
                                      : "--tie-on-offset: the offset well's tie-on is required with its stations");
  const std::vector<std::pair<std::string, std::string>> lines = named_files(x.as_built, "--as-built"),
                                                           paths = named_files(x.paths, "--offset-path");
  std::vector<std::string> inputs{x.ref, x.off, x.model, x.model_offset, x.reference};
  for (const auto& list : {lines, paths})
    for (const auto& [name, file] : list) inputs.push_back(file);
  check_outputs(inputs, {x.output, x.report});
  const SiteReference ref = required_site_reference(x.reference, x.site);
  StationUnits ur, uo;
  set_current_input(x.ref);
  const std::vector<BoreStation> rs = read_bore_stations(x.ref, ref, &ur);
  const ErrorModel mr = x.model.empty() ? builtin_rev5_model() : load_error_model(x.model);
  const TieOn tie = tie_on_from(x.tie, ur, "--tie-on");
  std::vector<OffsetRows> offsets;
  if (!x.off.empty()) {
    set_current_input(x.off);
    const std::vector<BoreStation> os = read_bore_stations(x.off, ref, &uo);
    const ErrorModel mo = x.model_offset.empty() ? mr : load_error_model(x.model_offset);
    std::optional<double> kick;
    if (x.kick_off) kick = *x.kick_off * ur.depth_to_m;
    WellSeparation w = separate_wells(rs, mr, tie, os, mo, tie_on_from(x.tie_offset, uo, "--tie-on-offset"), ref, kick, x.o);
    offsets.push_back(named(std::filesystem::path(x.off).stem().string(), false, std::move(w)));
  }
  for (const auto& [name, file] : paths) {
    set_current_input(file);
    offsets.push_back(named(name, false, separate_from_path(rs, mr, tie, ref, read_path_csv(file, ref.depth_to_m()), x.o)));
  }
  for (const auto& [name, file] : lines) {
    set_current_input(file);
    AsBuiltLine line = read_as_built(file, x.as_built_sigma);
    line.name = name;
    offsets.push_back(named(name, true, separate_from_line(rs, mr, tie, ref, line, x.o)));
  }
  std::vector<std::pair<std::filesystem::path, std::string>> files{{x.output, separation_csv(offsets, ref)}};
  if (!x.report.empty()) files.emplace_back(x.report, separation_page(offsets, ref, x));
  write_outputs(files);
  print_least(offsets, ref);
  return kExitOk;
}

}  // namespace

Action add_separation(CLI::App& app) {
  auto a = std::make_shared<SeparationArgs>();
  app.add_option("reference-stations", a->ref, "the reference well's stations (the bore drilled), as path takes them")->required();
  app.add_option("offset-stations", a->off, "the offset well's stations (the existing line), with --tie-on-offset");
  app.add_option("--as-built", a->as_built,
                 "an as-built line as NAME=FILE (AS_BUILT.csv: north_m, east_m, tvd_m and sigma_m, or sigma_north_m, "
                 "sigma_east_m, sigma_tvd_m; docs/anticollision.md); repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--offset-path", a->paths,
                 "a path hddcal wrote (PATH.csv of path, job or intersect: a fused path with its covariance) as NAME=FILE, "
                 "its md in the reference's depth units; repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--as-built-sigma", a->as_built_sigma, "the σ per axis (m) of an as-built line without σ columns")
      ->check(positive());
  app.add_option("--model", a->model, "error model: an OWSG table or sheet (CSV), or a shipped model by name (`hddcal models`); default: ISCWSA-MWD-Rev5");
  app.add_option("--model-offset", a->model_offset, "the offset well's error model (default: --model)");
  app.add_option("--reference", a->reference, "site reference data (JSON); or --site and --date");
  add_site_options(app, a->site, false);
  app.add_option("--tie-on", a->tie, "the reference well's tie-on: MD,INC,AZ,NORTH,EAST,TVD")->delimiter(',')->expected(6)->required();
  app.add_option("--tie-on-offset", a->tie_offset, "the offset well's tie-on in the same frame")->delimiter(',')->expected(6);
  app.add_option("--kick-off", a->kick_off,
                 "the offset is a sidetrack of the reference from this md (its depth units): both wells' uncertainty "
                 "zero there, rows from there on");
  app.add_option("--radius", a->o.radius_reference_m, "the reference hole's radius, m")->capture_default_str()->check(non_negative());
  app.add_option("--radius-offset", a->o.radius_offset_m, "the offset's radius, m")->capture_default_str()->check(non_negative());
  app.add_option("--k", a->o.k, "the rule's σ multiple")->capture_default_str()->check(positive());
  app.add_option("--surface-margin", a->o.surface_margin_m, "S_m, m")->capture_default_str()->check(non_negative());
  app.add_option("--sigma-pa", a->o.sigma_pa_m, "project-ahead σ, m")->capture_default_str()->check(non_negative());
  app.add_option("--levels", a->levels,
                 "the action levels STOP,CAUTION: an SF below STOP is stop, below CAUTION caution, else clear "
                 "(default 1.0,1.5)")
      ->delimiter(',')
      ->expected(2);
  app.add_option("--report", a->report,
                 "an HTML page: the least SF and its level first, SF along the bore with the levels as bands, the "
                 "travelling cylinder, plan and section at the closest approach with both 95 % ellipses");
  app.add_option("-o,--output", a->output, "per reference station and local minimum between them: kind, md, md_unit, offset_md, distance_m, clearance_m, "
                 "sigma_s_m, separation_factor, level, highside_deg, offset_direction (CSV)")->required();
  return [a]() { return run_separation(*a); };
}

}  // namespace hddcal::cli
