#include "hddcal/output/records_report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "hddcal/output/report.hpp"

namespace hddcal {
namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

/// A CSV cell: quoted where it holds a comma or a quote.
std::string cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string unit_suffix(const std::string& unit) { return unit == "deg" ? "°" : unit.empty() ? "" : " " + unit; }

}  // namespace

std::string records_list_text(const std::vector<CalibrationRecord>& records) {
  std::string s = fmt::format("{:>6}  {:<16} {:<10}  {:<6} {:>8}  {:<12}  {}\n", "id", "unit", "date", "method", "temp °C",
                              "procedure", "flags");
  for (const auto& r : records)
    s += fmt::format("{:>6}  {:<16} {:<10}  {:<6} {:>8}  {:<12}  {}\n", r.id, r.unit, r.date, r.method,
                     r.temperature_c ? fmt::format("{:.1f}", *r.temperature_c) : "–", r.procedure_sha256.substr(0, 12),
                     r.flags.empty() ? "–" : joined(r.flags));
  return s;
}

std::string records_diff_text(const std::string& unit, const std::vector<CalibrationPair>& pairs) {
  std::string s;
  if (pairs.empty()) return fmt::format("unit {}: fewer than two calibrations to compare\n", unit);
  std::size_t changed = 0, untested = 0;
  for (const auto& p : pairs) {
    s += fmt::format("{} → {} (records {} → {}): ", p.from.date, p.to.date, p.from.id, p.to.id);
    const std::string notes = p.notes.empty() ? "" : fmt::format(" [made differently: {}]", joined(p.notes));
    if (p.tested == 0) {
      ++untested;
      s += fmt::format("cannot compare: no parameter has a σ in both calibrations{}\n", notes);
      continue;
    }
    if (p.significant.empty()) {
      s += fmt::format("no change beyond what the calibrations tell apart (|z| ≤ {:.2f} for the {} with a σ){}\n",
                       p.z_bound, p.tested, notes);
      continue;
    }
    ++changed;
    s += fmt::format("{} significant (|z| > {:.2f}){}\n", p.significant.size(), p.z_bound, notes);
    for (const auto& c : p.significant)
      s += fmt::format("  {} {:+.4g}{} ±{:.2g} ({:.0f}σ): the unit changed\n", c.parameter, c.change, unit_suffix(c.unit), c.sigma,
                       std::abs(c.z));
  }
  s += fmt::format("unit {}: {} of {} pairs changed{}\n", unit, changed, pairs.size(),
                   untested ? fmt::format(", {} could not be compared", untested) : "");
  return s;
}

std::string records_diff_json(const std::string& unit, const std::vector<CalibrationPair>& pairs) {
  nlohmann::ordered_json j{{"unit", unit}, {"pairs", nlohmann::ordered_json::array()}};
  for (const auto& p : pairs) {
    nlohmann::ordered_json sig = nlohmann::ordered_json::array();
    for (const auto& c : p.significant)
      sig.push_back({{"parameter", c.parameter}, {"change", c.change}, {"sigma", c.sigma}, {"unit", c.unit}, {"z", c.z}});
    j["pairs"].push_back({{"from", p.from.id}, {"to", p.to.id}, {"from_date", p.from.date}, {"to_date", p.to.date},
                          {"significant", sig}, {"z_bound", p.z_bound}, {"tested", p.tested},
                          {"comparable", p.tested > 0}, {"notes", p.notes}});
  }
  return j.dump(1) + "\n";
}

std::string records_to_csv(const std::vector<CalibrationRecords::History>& histories) {
  std::string s = "record,unit,date,procedure_sha256,temperature_c,method,flags,parameter,value,sigma,parameter_unit\n";
  for (const auto& h : histories)
    for (std::size_t i = 0; i < h.records.size(); ++i) {
      const CalibrationRecord& r = h.records[i];
      const std::string head = fmt::format("{},{},{},{},{},{},{}", r.id, cell(r.unit), r.date, r.procedure_sha256,
                                           r.temperature_c ? fmt::format("{:.3f}", *r.temperature_c) : "", r.method,
                                           cell(joined(r.flags)));
      for (const auto& p : h.parameters[i])
        s += fmt::format("{},{},{:.10g},{:.6g},{}\n", head, cell(p.name), p.value, p.sigma, p.unit);
    }
  return s;
}

std::string certificate_html(const CalibrationRecords::History& h, std::size_t index, const Calibration& calibration,
                             const std::string& generated) {
  const CalibrationRecord& r = h.records.at(index);
  ReportCertificate c{r.unit, r.date, r.procedure_sha256, r.method, r.id, r.temperature_c, r.flags, {}};
  // Each angle of the unit's calibrations, in the order stored: the record's parameters by name.
  for (const auto& p : h.parameters.at(index)) {
    if (p.unit != "deg") continue;
    ReportCertificate::History series{p.name, p.unit, {}, {}, {}, {}};
    for (std::size_t k = 0; k < h.records.size(); ++k)
      for (const auto& q : h.parameters[k])
        if (q.name == p.name) {
          series.record_id.push_back(h.records[k].id), series.date.push_back(h.records[k].date);
          series.value.push_back(q.value), series.sigma.push_back(q.sigma);
        }
    c.history.push_back(std::move(series));
  }
  ReportInput in;
  in.title = fmt::format("hddcal calibration certificate: unit {}, record {}", r.unit, r.id);
  in.generated = generated;
  in.calibration = &calibration;
  in.certificate = std::move(c);
  return report_html(in);
}

}  // namespace hddcal
