#include "output/thermal_plot.hpp"

#include <cmath>

namespace hddcal::detail {
namespace {

using json = nlohmann::ordered_json;

/// Points of the curves over the range.
constexpr int kThermalPoints = 61;

/// One quantity's curve per axis with its 2σ band: value(i, ΔT) and the index of the first of
/// its `degree` coefficients for axis i in the parameter vector.
template <typename Value>
json curves(const TriadThermal& th, int degree, int first, double scale, const Value& value, const std::vector<double>& T,
            double t_ref) {
  json axes = json::array();
  for (int i = 0; i < 3; ++i) {
    json v = json::array(), band = json::array();
    for (double t : T) {
      const double dT = t - t_ref;
      Eigen::VectorXd g = Eigen::VectorXd::Zero(th.parameter_count());
      for (int n = 1; n <= degree; ++n) g[first + i * degree + n - 1] = std::pow(dT, n);
      const double var = th.covariance.rows() == g.size() ? g.dot(th.covariance * g) : 0.0;
      v.push_back(scale * value(i, dT));
      band.push_back(2.0 * scale * std::sqrt(std::max(var, 0.0)));
    }
    axes.push_back({{"value", v}, {"band", band}});
  }
  return axes;
}

/// Each shot's |f_H| − mean, raw and compensated.
json magnitudes(const TriadCalibration& t, std::size_t k, const Recording& chamber, double t_ref) {
  json raw = json::array(), comp = json::array(), temp = json::array();
  std::vector<double> r, c;
  for (const auto& s : chamber.steps) {
    if (!s.temperature_c) continue;
    const Eigen::Vector3d m = s.readings[k];
    r.push_back(t.to_housing(m).norm());
    c.push_back(t.thermal ? t.to_housing(t.thermal->to_reference(m, t.offset, *s.temperature_c - t_ref)).norm() : r.back());
    temp.push_back(*s.temperature_c);
  }
  double mr = 0, mc = 0;
  for (std::size_t i = 0; i < r.size(); ++i) mr += r[i] / r.size(), mc += c[i] / c.size();
  for (std::size_t i = 0; i < r.size(); ++i) raw.push_back(r[i] - mr), comp.push_back(c[i] - mc);
  return {{"temperature_c", temp}, {"raw", raw}, {"compensated", comp}};
}

}  // namespace

json thermal_plot_json(const Calibration& cal, const Recording* chamber) {
  if (!cal.thermal) return nullptr;
  const ThermalCalibration& rec = *cal.thermal;
  const double pad = 0.1 * std::max(rec.max_c - rec.min_c, 1.0);
  std::vector<double> T;
  for (int p = 0; p < kThermalPoints; ++p)
    T.push_back(rec.min_c - pad + (rec.max_c - rec.min_c + 2 * pad) * p / (kThermalPoints - 1));
  json triads = json::array();
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    const TriadCalibration& t = cal.triads[k];
    json tr{{"name", t.triad.name}, {"unit", t.triad.unit()}, {"temperature_c", T}};
    if (t.thermal) {
      const TriadThermal& th = *t.thermal;
      tr["offset_degree"] = th.offset_degree;
      tr["sensitivity_degree"] = th.sensitivity_degree;
      tr["offset"] = curves(th, th.offset_degree, 0, 1.0, [&](int i, double dT) { return th.offset_drift(dT)[i]; }, T,
                            rec.reference_c);
      tr["sensitivity_ppm"] = curves(th, th.sensitivity_degree, 3 * th.offset_degree, 1e6,
                                     [&](int i, double dT) { return th.sensitivity_factor(dT)[i] - 1.0; }, T, rec.reference_c);
    }
    if (chamber)
      for (std::size_t c = 0; c < chamber->triads.size(); ++c)
        if (chamber->triads[c].name == t.triad.name) tr["magnitude"] = magnitudes(t, c, *chamber, rec.reference_c);
    triads.push_back(tr);
  }
  return {{"reference_c", rec.reference_c}, {"min_c", rec.min_c}, {"max_c", rec.max_c}, {"notes", rec.notes},
          {"triads", triads}};
}

}  // namespace hddcal::detail
