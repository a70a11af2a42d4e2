// The separation factor and each well's position σ against ISCWSA's standard set of well paths
// for evaluating clearance scenarios (revision 4, 17 May 2017; tests/data/iscwsa/clearance/,
// as the welleng repository's tests carry it): a reference well and eleven offsets, one of them a
// sidetrack, under the ISCWSA MWD Rev4 model, with the set's σ (high side, lateral, along hole)
// per station and its separation factor at every reference station.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "hddcal/core/rotation.hpp"
#include "hddcal/io/error_model_reader.hpp"
#include "hddcal/io/site_reference_json.hpp"
#include "hddcal/navigation/borepath/separation.hpp"

namespace hddcal {
namespace {

const std::filesystem::path kSet = std::filesystem::path(HDDCAL_TEST_DATA) / "iscwsa";

struct SetWell {
  std::vector<BoreStation> stations;
  std::vector<Eigen::Vector3d> position_N;
  std::vector<Eigen::Vector3d> sigma_hla;  // the set's 1σ: high side, lateral, along hole (m)
};

std::map<std::string, SetWell> read_wells() {
  std::ifstream in(kSet / "clearance" / "wells.csv");
  std::string line;
  std::getline(in, line);
  std::map<std::string, SetWell> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string name, f;
    std::getline(ss, name, ',');
    double v[9];
    for (double& x : v) {
      std::getline(ss, f, ',');
      x = std::stod(f);
    }
    SetWell& w = out[name];
    w.stations.push_back({v[0], deg2rad(v[1]), deg2rad(v[2]), std::to_string(v[0])});
    w.position_N.emplace_back(v[3], v[4], v[5]);
    w.sigma_hla.emplace_back(v[6], v[7], v[8]);
  }
  return out;
}

std::map<std::string, std::vector<std::pair<double, double>>> read_sf() {
  std::ifstream in(kSet / "clearance" / "sf.csv");
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::vector<std::pair<double, double>>> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string name, md, sf;
    std::getline(ss, name, ',');
    std::getline(ss, md, ',');
    std::getline(ss, sf, ',');
    out[name].emplace_back(std::stod(md), std::stod(sf));
  }
  return out;
}

ErrorModel rev4() {
  ErrorModel m = read_error_model(kSet / "mwd-rev4.example-1.model.csv");
  m.info = read_error_model_info(kSet / "mwd-rev4.example-1.model-info.json");
  return m;
}

BorePath path_of(const SetWell& w, const ErrorModel& model, const SiteReference& ref) {
  BorePathOptions o;
  o.uncertainty = options_for(model);
  o.uncertainty.per_source = false;
  o.tie_on = TieOn{w.stations.front(), w.position_N.front()};
  return compute_bore_path(w.stations, model, ref, o);
}

/// σ along the high side, lateral and along hole of a covariance in N at a station.
Eigen::Vector3d sigma_hla(const Eigen::Matrix3d& C, const BoreStation& s) {
  const double si = std::sin(s.inclination_rad), ci = std::cos(s.inclination_rad);
  const double sa = std::sin(s.azimuth_rad), ca = std::cos(s.azimuth_rad);
  const Eigen::Vector3d h(ci * ca, ci * sa, -si), l(-sa, ca, 0.0), a(si * ca, si * sa, ci);
  return {std::sqrt(h.dot(C * h)), std::sqrt(l.dot(C * l)), std::sqrt(a.dot(C * a))};
}

TEST(SeparationIscwsa, EveryWellsSigmaMatchesTheSet) {
  const SiteReference ref = read_site_reference(kSet / "clearance" / "reference.json");
  const ErrorModel model = rev4();
  const auto wells = read_wells();
  ASSERT_EQ(wells.size(), 12u);
  int n = 0, bad = 0;
  double worst = 0, worst_big = 0;
  for (const auto& [name, w] : wells) {
    const BorePath p = path_of(w, model, ref);
    for (std::size_t k = 0; k < w.stations.size(); ++k) {
      EXPECT_LT((p.survey.position_N[k] - w.position_N[k]).norm(), 0.01) << name << " md " << w.stations[k].md_m;
      const Eigen::Vector3d s = sigma_hla(p.survey.covariance_N[k], w.stations[k]);
      for (int j = 0; j < 3; ++j) {
        // The issue's 3 %. The set's document claims agreement between programs "to the second
        // decimal place for values greater than 0.3 m"; below that, where implementations differ
        // (how a first course below a kick-off takes the tie-on's errors), to 0.02 m.
        const double set = w.sigma_hla[k][j], e = std::abs(s[j] - set);
        if (set > 0.3) {
          worst_big = std::max(worst_big, e / set);
          EXPECT_LE(e, 0.03 * set) << name << " md " << w.stations[k].md_m << " " << "HLA"[j];
        } else {
          EXPECT_LE(e, std::max(0.03 * set, 0.02)) << name << " md " << w.stations[k].md_m << " " << "HLA"[j];
        }
        ++n;
        worst = std::max(worst, e / (0.03 * set + 1e-4));
        if (e > 0.03 * set + 1e-4) ++bad;  // 3 % beyond the listing's last printed digit
      }
    }
  }
  std::printf("σ: %d of %d outside 3 %% (+ 0.1 mm), worst %.2f of it; above 0.3 m worst %.2f %%\n", bad, n, worst,
              100 * worst_big);
}

TEST(SeparationIscwsa, SeparationFactorMatchesTheSet) {
  const SiteReference ref = read_site_reference(kSet / "clearance" / "reference.json");
  const ErrorModel model = rev4();
  const auto wells = read_wells();
  const auto sfs = read_sf();
  ASSERT_EQ(sfs.size(), 11u);
  const SetWell& r = wells.at("Reference well");
  SeparationOptions o;  // the set's rule (rule.json): k 3.5, S_m 0.3 m, σ_pa 0.5 m
  o.k = 3.5, o.surface_margin_m = 0.3, o.sigma_pa_m = 0.5;
  o.radius_reference_m = 0.4572, o.radius_offset_m = 0.3048;  // 36 in and 24 in hole and casing
  int n = 0, bad = 0;
  for (const auto& [name, expect] : sfs) {
    const SetWell& w = wells.at(name);
    // The sidetrack (well 10, from the reference's md 900 m): both wells' uncertainty zero at
    // the kick-off, as the set's document has it; the SF from there on.
    const bool sidetrack = w.stations.front().md_m > 0;
    const WellSeparation sep = separate_wells(r.stations, model, TieOn{r.stations.front(), r.position_N.front()}, w.stations,
                                              model, TieOn{w.stations.front(), w.position_N.front()}, ref,
                                              sidetrack ? std::optional<double>(w.stations.front().md_m) : std::nullopt, o);
    // The set lists the stations' SF: the rows of kind station (the minima between them apart,
    // each below its neighbouring stations' least).
    std::vector<SeparationRow> rows;
    for (const auto& x : sep.rows)
      if (x.kind == SeparationRow::Kind::Station) rows.push_back(x);
    ASSERT_EQ(rows.size(), expect.size());
    double worst = 0;
    for (std::size_t k = 0; k < expect.size(); ++k) {
      const SeparationRow& row = rows[k];
      EXPECT_DOUBLE_EQ(row.md_m, expect[k].first);
      const double tol = 0.02 * std::abs(expect[k].second) + 0.01;
      const double e = std::abs(row.separation_factor - expect[k].second);
      worst = std::max(worst, e / tol);
      ++n;
      EXPECT_LE(e, tol) << name << " md " << row.md_m;
      if (e > tol) {
        ++bad;
        std::printf("%s md %g: SF %.4f set %.4f (D %.3f σS %.4f)\n", name.c_str(), row.md_m, row.separation_factor, expect[k].second, row.distance_m, row.sigma_s_m);
      }
    }
    // The offset's least SF, where the rule bites.
    const auto least = std::min_element(expect.begin(), expect.end(), [](auto& a, auto& b) { return a.second < b.second; });
    const double got = rows[static_cast<std::size_t>(least - expect.begin())].separation_factor;
    EXPECT_NEAR(got, least->second, 0.02 * std::abs(least->second) + 0.01) << name << ": its least SF";
    std::printf("%s: least SF %.4f (set %.4f), worst %.2f of the tolerance\n", name.c_str(), got, least->second, worst);
  }
  std::printf("SF: %d of %d outside 2 %% + 0.01\n", bad, n);
  EXPECT_EQ(n, 1069);  // 10 offsets × 100 reference stations, the sidetrack × 69
}

}  // namespace
}  // namespace hddcal
