#include "hddcal/estimation/thermal_calibrator.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "estimation/solver.hpp"
#include "hddcal/core/errors.hpp"

namespace hddcal {
namespace {

/// The solver's unknowns are the coefficients of τ = ΔT / kScaleC (°C), so that every column of
/// the Jacobian has the same order of magnitude whatever the degree.
constexpr double kScaleC = 50.0;
/// Fewest distinct temperatures a thermal recording needs: two to fit a slope, one held out.
constexpr int kMinTemperatures = 3;

/// One chamber shot of one triad.
struct Shot {
  Eigen::Vector3d m;  ///< the raw reading (unit)
  double tau = 0.0;   ///< (T − T_ref) / kScaleC
  int temperature = 0;  ///< index of its temperature
};

/// What a triad's residuals need of its calibration at T_ref.
struct TriadModel {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();  ///< Cᵀ K⁻¹
  const AxisNonlinearity* nonlinearity = nullptr;
  int offset_degree = 0, sensitivity_degree = 0;
  int count() const { return 3 * (offset_degree + sensitivity_degree); }
};

/// r = |M N(v)| − F with v = (m − o − w(τ)) ⊘ k(τ), c the coefficients of τ in TriadThermal's
/// parameter order (offsets in the triad's unit, sensitivities dimensionless).
template <typename T>
T magnitude_residual(const Shot& s, const TriadModel& t, const T* c, const T& F) {
  Eigen::Matrix<T, 3, 1> v;
  int j = 0;
  T w[3], k[3];
  for (int i = 0; i < 3; ++i) {
    w[i] = T(0);
    for (int n = 1; n <= t.offset_degree; ++n) w[i] += c[j++] * T(std::pow(s.tau, n));
  }
  for (int i = 0; i < 3; ++i) {
    k[i] = T(1);
    for (int n = 1; n <= t.sensitivity_degree; ++n) k[i] += c[j++] * T(std::pow(s.tau, n));
  }
  for (int i = 0; i < 3; ++i) v[i] = (T(s.m[i] - t.offset[i]) - w[i]) / k[i];
  if (t.nonlinearity) {
    T nl[kNonlinearTerms];
    for (int q = 0; q < kNonlinearTerms; ++q) nl[q] = T(t.nonlinearity->coefficients[static_cast<std::size_t>(q)]);
    v = linearised_reading<T>(v, nl, t.nonlinearity->shape, t.nonlinearity->scale);
  }
  return (t.M.cast<T>() * v).norm() - F;
}

/// Ceres' residual of one shot (dynamic: the coefficients' count depends on the degrees).
struct MagnitudeCost {
  Shot shot;
  const TriadModel* model;
  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    const bool any = model->count() > 0;
    r[0] = magnitude_residual<T>(shot, *model, any ? p[0] : nullptr, any ? p[1][0] : p[0][0]);
    return true;
  }
};

/// A fit of one degree pair: the coefficients (of τ), F and the sum of squares.
struct Fit {
  Eigen::VectorXd c;
  double F = 0.0;
  double cost = 0.0;  ///< Σ r² (unit²)
  std::size_t shots = 0;
};

/// The start of F: the shots' mean magnitude as the calibration at T_ref corrects them.
double mean_magnitude(const std::vector<Shot>& shots, const TriadModel& model) {
  double F = 0.0;
  for (const auto& s : shots) F += (model.M * (s.m - model.offset)).norm() / static_cast<double>(shots.size());
  return F;
}

/// Least squares over the shots not at temperature `left_out` (−1: all), F from `start_F`.
Fit fit_triad(const std::vector<Shot>& shots, const TriadModel& model, int left_out, double start_F,
              ceres::Problem** keep = nullptr) {
  Fit f;
  f.F = start_F;
  f.c = Eigen::VectorXd::Zero(model.count());
  auto problem = std::make_unique<ceres::Problem>();
  for (const auto& s : shots) {
    if (s.temperature == left_out) continue;
    auto* cost = new ceres::DynamicAutoDiffCostFunction<MagnitudeCost, 4>(new MagnitudeCost{s, &model});
    std::vector<double*> blocks;
    if (model.count() > 0) cost->AddParameterBlock(model.count()), blocks.push_back(f.c.data());
    cost->AddParameterBlock(1);
    blocks.push_back(&f.F);
    cost->SetNumResiduals(1);
    problem->AddResidualBlock(cost, nullptr, blocks);
    ++f.shots;
  }
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = 100;
  o.function_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(o, problem.get(), &summary);
  if (!summary.IsSolutionUsable() || !f.c.allFinite() || !std::isfinite(f.F))
    throw SolverError("thermal: the magnitude fit failed: " + summary.message);
  f.cost = 2.0 * summary.final_cost;
  if (keep) *keep = problem.release();
  return f;
}

/// The held-out sum of squares over every temperature left out in turn, and the shots it covers.
double held_out(const std::vector<Shot>& shots, const TriadModel& model, int temperatures, double start_F) {
  double sum = 0.0;
  for (int t = 0; t < temperatures; ++t) {
    const Fit f = fit_triad(shots, model, t, start_F);
    for (const auto& s : shots)
      if (s.temperature == t) sum += std::pow(magnitude_residual<double>(s, model, f.c.data(), f.F), 2);
  }
  return sum / static_cast<double>(shots.size());
}

/// The shots' temperatures grouped: shots within `gap` of their group's first (sorted) are one,
/// so that a ramp (a chamber warming steadily, shots 0.5 °C apart) makes groups `gap` wide
/// instead of chaining into one.
std::vector<int> temperature_groups(const std::vector<double>& T, double gap, std::vector<double>& centres) {
  std::vector<std::size_t> order(T.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return T[a] < T[b]; });
  std::vector<int> group(T.size(), 0);
  std::vector<double> sum;
  std::vector<int> count;
  double first = 0.0;
  for (std::size_t r = 0; r < order.size(); ++r) {
    if (r == 0 || T[order[r]] - first > gap) sum.push_back(0.0), count.push_back(0), first = T[order[r]];
    group[order[r]] = static_cast<int>(sum.size()) - 1;
    sum.back() += T[order[r]];
    ++count.back();
  }
  centres.clear();
  for (std::size_t g = 0; g < sum.size(); ++g) centres.push_back(sum[g] / count[g]);
  return group;
}

/// Greedy forward selection of the degree pair by the held-out score; `notes` gets the path.
TriadModel choose_degrees(const std::vector<Shot>& shots, TriadModel model, int temperatures, int max_degree,
                          const ThermalOptions& o, const std::string& name, const std::string& unit,
                          std::vector<std::string>& notes) {
  const double start = mean_magnitude(shots, model);
  double score = held_out(shots, model, temperatures, start);
  std::string path = fmt::format("{}: held-out rms {:.4g} {} with no terms", name, std::sqrt(score), unit);
  for (;;) {
    TriadModel best = model;
    double best_score = score;
    for (int which = 0; which < 2; ++which) {
      TriadModel trial = model;
      int& d = which == 0 ? trial.offset_degree : trial.sensitivity_degree;
      if (d >= max_degree) continue;
      ++d;
      const double s = held_out(shots, trial, temperatures, start);
      if (s < best_score) best = trial, best_score = s;
    }
    if (!(best_score < score * (1.0 - o.min_gain))) break;
    model = best;
    score = best_score;
    path += fmt::format(", {:.4g} with offset degree {} and sensitivity degree {}", std::sqrt(score),
                        model.offset_degree, model.sensitivity_degree);
  }
  notes.push_back(path + fmt::format(" (a step taken where it lowers the mean square by ≥ {:g} %)", 100 * o.min_gain));
  return model;
}

/// The chosen fit on every shot, its coefficients in °C and their covariance s² (JᵀJ)⁻¹.
TriadThermal final_fit(const std::vector<Shot>& shots, const TriadModel& model, const std::string& name) {
  ceres::Problem* raw = nullptr;
  const Fit f = fit_triad(shots, model, -1, mean_magnitude(shots, model), &raw);
  std::unique_ptr<ceres::Problem> problem(raw);
  TriadThermal th;
  th.offset_degree = model.offset_degree;
  th.sensitivity_degree = model.sensitivity_degree;
  const int n = model.count();
  // From coefficients of τ to those of ΔT: c_n / kScaleCⁿ, the degree n of each in order.
  Eigen::VectorXd scale(n);
  int j = 0;
  for (int q = 0; q < 2; ++q)
    for (int i = 0; i < 3; ++i)
      for (int d = 1; d <= (q == 0 ? model.offset_degree : model.sensitivity_degree); ++d)
        scale[j++] = std::pow(kScaleC, -d);
  th.set_parameters(f.c.cwiseProduct(scale));
  const double dof = static_cast<double>(shots.size()) - n - 1;
  if (!(dof > 0)) throw ArgumentError(fmt::format("thermal: {} has fewer shots than coefficients", name));
  std::vector<std::string> names;
  for (int q = 0; q < n; ++q) names.push_back(fmt::format("{} thermal coefficient {}", name, q));
  names.push_back(name + " chamber field");
  std::vector<double*> blocks;
  if (n > 0) blocks.push_back(const_cast<double*>(f.c.data()));
  blocks.push_back(const_cast<double*>(&f.F));
  const Eigen::MatrixXd cov = detail::covariance_or_throw(detail::dense_jacobian(*problem, blocks), names) * (f.cost / dof);
  th.covariance = scale.asDiagonal() * cov.topLeftCorner(n, n) * scale.asDiagonal();
  return th;
}

/// Each coefficient with its σ, and whether the recording determined it (σ ≤ ½ prior).
void record_terms(const TriadThermal& th, const Triad& triad, const ThermalOptions& o, ThermalCalibration& rec) {
  int j = 0;
  for (int q = 0; q < 2; ++q)
    for (int i = 0; i < 3; ++i)
      for (int d = 1; d <= (q == 0 ? th.offset_degree : th.sensitivity_degree); ++d, ++j) {
        ThermalTerm t;
        t.triad = triad.name;
        t.quantity = q == 0 ? "offset" : "sensitivity";
        t.axis = i;
        t.degree = d;
        t.value = (q == 0 ? th.offset_coefficients : th.sensitivity_coefficients)(i, d - 1);
        t.sigma = std::sqrt(std::max(th.covariance(j, j), 0.0));
        const double prior1 = q == 1 ? o.sensitivity_prior_per_c
                              : triad.kind == TriadKind::Accelerometer ? o.acc_offset_prior_mg_per_c
                                                                       : o.mag_offset_prior_nT_per_c;
        t.determined = t.sigma <= 0.5 * prior1 / std::pow(o.prior_span_c, d - 1);
        if (!t.determined)
          rec.notes.push_back(fmt::format("{} {} {} degree {}: σ {:.3g} is more than half the prior's: the recording's "
                                          "{:g} … {:g} °C does not determine it",
                                          triad.name, t.quantity, "xyz"[i], d, t.sigma, rec.min_c, rec.max_c));
        rec.terms.push_back(t);
      }
}

/// A note for each temperature whose shots turn the triad too little to tell its offset from
/// its sensitivity: the smallest eigenvalue of the mean d dᵀ of their directions below 0.05
/// (1/3 for directions uniform over the sphere).
void check_orientations(const std::vector<Shot>& shots, const std::vector<double>& centres, const Triad& triad,
                        std::vector<std::string>& notes) {
  for (std::size_t g = 0; g < centres.size(); ++g) {
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    int n = 0;
    for (const auto& s : shots)
      if (s.temperature == static_cast<int>(g)) S += s.m.normalized() * s.m.normalized().transpose(), ++n;
    const double lo = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S / std::max(n, 1)).eigenvalues()[0];
    if (lo < 0.05)
      notes.push_back(fmt::format("{}: the {} shots at {:.1f} °C turn it too little (smallest direction moment {:.3f}): "
                                  "there its offset and sensitivity trade",
                                  triad.name, n, centres[g], lo));
  }
}

}  // namespace

void ThermalOptions::validate() const {
  if (reference_c && !(*reference_c >= kMinPlausibleTemperatureC && *reference_c <= kMaxPlausibleTemperatureC))
    throw ArgumentError(fmt::format("thermal: T_ref must be within {:g} … {:g} °C", kMinPlausibleTemperatureC,
                                    kMaxPlausibleTemperatureC));
  if (max_degree < 1 || max_degree > kMaxThermalDegree)
    throw ArgumentError(fmt::format("thermal: the highest degree must be 1 … {}", kMaxThermalDegree));
  if (!(min_gain >= 0 && min_gain < 1)) throw ArgumentError("thermal: the minimum gain must be in [0, 1)");
  for (double v : {same_temperature_c, acc_offset_prior_mg_per_c, mag_offset_prior_nT_per_c, sensitivity_prior_per_c,
                   prior_span_c})
    if (!(v > 0) || !std::isfinite(v)) throw ArgumentError("thermal: temperatures and priors must be finite and > 0");
}

std::optional<double> recording_temperature(const Recording& rec) {
  double sum = 0.0;
  int n = 0;
  for (const auto& s : rec.steps)
    if (s.temperature_c) sum += *s.temperature_c, ++n;
  if (n == 0) return std::nullopt;
  return sum / n;
}

Calibration calibrate_thermal(const Calibration& base, const Recording& procedure, const Recording& chamber,
                              const ThermalOptions& o) {
  o.validate();
  const std::optional<double> t_ref = o.reference_c ? o.reference_c : recording_temperature(procedure);
  if (!t_ref)
    throw ArgumentError("thermal: the procedure has no temperature_c column: give its temperature (T_ref)");
  std::vector<double> T;
  for (const auto& s : chamber.steps) {
    if (!s.temperature_c) throw InputError(chamber.source, s.line, 1, "a thermal shot needs its temperature_c");
    T.push_back(*s.temperature_c);
  }
  Calibration out = base;
  ThermalCalibration rec;
  rec.reference_c = *t_ref;
  rec.source = chamber.source;
  std::vector<double> centres;
  const std::vector<int> group = temperature_groups(T, o.same_temperature_c, centres);
  rec.temperatures = static_cast<int>(centres.size());
  if (rec.temperatures < kMinTemperatures)
    throw ArgumentError(fmt::format("thermal: {} has {} temperature(s); at least {} are needed (two to fit, one held out)",
                                    chamber.source, rec.temperatures, kMinTemperatures));
  rec.min_c = *std::min_element(T.begin(), T.end());
  rec.max_c = *std::max_element(T.begin(), T.end());
  const int max_degree = std::min(o.max_degree, rec.temperatures - 2);
  if (max_degree < o.max_degree)
    rec.notes.push_back(fmt::format("{} temperatures: degrees above {} cannot be tested out of sample", rec.temperatures,
                                    max_degree));
  for (std::size_t k = 0; k < chamber.triads.size(); ++k) {
    const Triad& triad = chamber.triads[k];
    TriadCalibration* tc = nullptr;
    for (auto& t : out.triads)
      if (t.triad.name == triad.name) tc = &t;
    if (!tc) throw ArgumentError(fmt::format("thermal: the calibration has no triad '{}'", triad.name));
    std::vector<Shot> shots;
    for (std::size_t s = 0; s < chamber.steps.size(); ++s)
      shots.push_back({chamber.steps[s].readings[k], (T[s] - *t_ref) / kScaleC, group[s]});
    check_orientations(shots, centres, triad, rec.notes);
    TriadModel model;
    model.offset = tc->offset;
    model.M = tc->correction_matrix();
    model.nonlinearity = tc->nonlinearity ? &*tc->nonlinearity : nullptr;
    model = choose_degrees(shots, model, rec.temperatures, max_degree, o, triad.name, triad.unit(), rec.notes);
    tc->thermal.reset();
    if (model.count() == 0) continue;
    tc->thermal = final_fit(shots, model, triad.name);
    record_terms(*tc->thermal, triad, o, rec);
  }
  out.thermal = rec;
  return out;
}

}  // namespace hddcal
