// The general model's estimator: the closed-form start (general_start.hpp), then maximum
// likelihood through the robust-fit driver, then the result with its observability report.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <optional>
#include <cmath>
#include <future>
#include <memory>

#include "estimation/general_model.hpp"
#include "estimation/general_start.hpp"
#include "estimation/robust_fit.hpp"
#include "estimation/solver.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/pointing.hpp"
#include "estimation/estimators.hpp"

namespace hddcal {
namespace {

bool scalar_on(const Recording& rec, const MlOptions& o) {
  return o.scalar == ScalarMode::On || (o.scalar == ScalarMode::Auto && has_static_shots(rec));
}

/// Per step its roll group's index (roll steps) or −1; every group must hold enough steps
/// to show its axis (ObservabilityError).
std::vector<int> group_of_steps(const Recording& rec, const std::vector<std::string>& groups,
                                const CoverageOptions& coverage) {
  if (groups.empty())
    throw ObservabilityError("the recording has no roll rotation: the misalignments need at least one roll group "
                             "(shots rolled about the housing axis at one pointing)");
  std::vector<int> group_of(rec.steps.size(), -1);
  for (std::size_t i = 0; i < rec.steps.size(); ++i)
    if (rec.steps[i].rotation == StepKind::Roll)
      group_of[i] = static_cast<int>(std::find(groups.begin(), groups.end(), rec.steps[i].group) - groups.begin());
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const auto n = std::count(group_of.begin(), group_of.end(), static_cast<int>(g));
    if (n < coverage.min_group_steps)
      throw ObservabilityError(fmt::format("roll group '{}' has only {} steps; at least {} are needed", groups[g], n,
                                           coverage.min_group_steps));
  }
  return group_of;
}

/// The observability report: every determined parameter with its σ (per-shot ones left
/// out), then every gauge with its reason.
void add_observability(Calibration& cal, const Recording& rec, const detail::GeneralProblem& model,
                       const std::vector<detail::Column>& columns, const Eigen::MatrixXd* cov, const MlOptions& options) {
  if (cov)
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (is_per_shot(columns[c].id.quantity)) continue;
      const auto i = static_cast<Eigen::Index>(c);
      cal.observability.push_back(
          {columns[c].id, columns[c].label, ParameterStatus::Determined, std::sqrt(std::max((*cov)(i, i), 0.0)), ""});
    }
  auto fixed = [&](const ParameterId& id, const std::string& note) {
    cal.observability.push_back({id, detail::parameter_label(id, rec), ParameterStatus::Fixed, 0.0, note});
  };
  const int acc = static_cast<int>(rec.accelerometer());
  fixed({Quantity::Field, static_cast<int>(rec.magnetometers().front()), 0},
        "W's azimuth: the first magnetometer's field has no x component");
  if (!model.has_azimuth())
    fixed({Quantity::Misalignment, acc, 2},
          "no position of known roll (an azimuth turn gives one): every roll misalignment is relative to the "
          "accelerometer's");
  if (model.scalar()) {
    fixed({Quantity::Field, acc, 2}, fmt::format("gravity held at {} mg: it sets the accelerometer's scale", options.gravity_mg));
    for (auto k : rec.magnetometers())
      fixed({Quantity::Scalar, static_cast<int>(k), 0},
            "a magnetometer's absolute scale needs a known field: sensitivities are relative to its x axis");
  }
}

/// A change of the non-linear terms is taken only when it lowers the mean held-out pointing
/// spread by at least this fraction (and every group's): a term the held-out shots do not
/// clearly support is not fitted, so a linear triad keeps none.
constexpr double kMinHeldOutGain = 0.10;

Calibration general_result(detail::GeneralProblem& model, const detail::RobustFit& fit, const Recording& rec,
                           const MlOptions& options);

/// What the search compares: the non-linear terms, whether the robust loss weighs the shots
/// (least squares otherwise: a systematic non-linearity is then not taken for outliers), and
/// per triad whether the static shots have an offset of their own (GeneralProblem).
struct Candidate {
  std::vector<NonlinearShape> shape;
  bool robust = true;
  std::vector<bool> static_offset;  ///< per triad (as many as `shape`)
  friend bool operator==(const Candidate&, const Candidate&) = default;
};

/// Where the search starts, and what it keeps when nothing is clearly better: every triad
/// linear, the loss the options ask for, no static offsets.
Candidate linear_candidate(const Recording& rec, const MlOptions& options) {
  const std::size_t nt = rec.triads.size();
  return {std::vector<NonlinearShape>(nt), options.huber_sigma > 0, std::vector<bool>(nt, false)};
}

/// A general model fitted to one recording, with what it refers to.
struct GeneralFit {
  detail::GeneralStart start;
  std::unique_ptr<detail::GeneralProblem> model;
  detail::RobustFit fit;
};

/// The general model of `rec` as `candidate` has it (its terms, its loss, its static offsets),
/// fitted: from its own start, or from `warm` (the parameters of an earlier fit of these steps)
/// with that fit's noise `sigma` taken as known.
GeneralFit fit_general(const Recording& rec, const MlOptions& options, const Candidate& candidate,
                       const detail::GeneralParameters* warm = nullptr, const std::vector<double>* sigma = nullptr) {
  const bool scalar = scalar_on(rec, options);
  const auto groups = roll_groups(rec);
  const std::vector<int> group_of = group_of_steps(rec, groups, options.coverage);
  GeneralFit f;
  f.start = warm ? detail::GeneralStart{*warm, {}}
                 : detail::general_start(rec, group_of, groups.size(), scalar, options.gravity_mg);
  f.model = std::make_unique<detail::GeneralProblem>(rec, group_of, f.start.parameters, scalar, options.estimate_tilt,
                                                     candidate.shape, candidate.static_offset);
  MlOptions fit_options = options;
  if (!candidate.robust) fit_options.huber_sigma = 0.0;
  // A warm fold only ranks candidates by their held-out spread: the intermediate solves' ends
  // (robust_fit.hpp) place it within 1e-2 of ½χ² of its optimum.
  f.fit = detail::fit_robustly(*f.model, rec, fit_options, "ml fit (general model)", warm ? sigma : nullptr,
                               warm ? detail::SolveStage::Intermediate : detail::SolveStage::Final);
  return f;
}

/// `rec` with only the steps `keep` holds.
Recording subset(const Recording& rec, const std::vector<bool>& keep) {
  Recording out;
  out.source = rec.source;
  out.triads = rec.triads;
  for (std::size_t i = 0; i < rec.steps.size(); ++i)
    if (keep[i]) out.steps.push_back(rec.steps[i]);
  return out;
}

/// Folds of at most this many shots are fitted from their own start, as the whole recording is;
/// larger ones from the whole recording's solution (the cost of a fold is then a few solver
/// steps). A fold's solution is a local optimum of a robust, non-linear fit: on the small real
/// recordings (SAP6, 24 shots) the two starts can end apart by a tenth of the spread.
constexpr std::size_t kFreshFoldShots = 100;

/// A fold of the cross-validation: the recording without one roll group (and with at most
/// kFoldStaticShots static shots), and where the search's fits of it start (the solution of
/// the last candidate taken; first the whole recording's fit restricted to these steps).
struct Fold {
  std::string group;
  Recording train;
  detail::GeneralParameters start;
};

/// A fold trains on at most this many static shots, evenly spaced through the recording's: the
/// held-out spread ranks candidates by the roll groups, and a few hundred shots fix the terms to a
/// fraction of their effect, so the folds' cost stops growing with the recording (the whole
/// recording is still fitted with every shot, once linear and once with the terms chosen).
constexpr std::size_t kFoldStaticShots = 250;

/// Per step of `rec` whether a fold trains on it: not in roll group `dropped`, and for a
/// static shot, one of kFoldStaticShots evenly spaced.
std::vector<bool> fold_steps(const Recording& rec, const std::vector<int>& group_of, int dropped) {
  const auto statics = static_cast<std::size_t>(
      std::count_if(rec.steps.begin(), rec.steps.end(), [](const Step& s) { return s.rotation == StepKind::Static; }));
  const std::size_t stride = std::max<std::size_t>(1, (statics + kFoldStaticShots - 1) / kFoldStaticShots);
  std::vector<bool> keep(rec.steps.size());
  std::size_t j = 0;
  for (std::size_t i = 0; i < rec.steps.size(); ++i)
    keep[i] = rec.steps[i].rotation == StepKind::Static ? j++ % stride == 0 : group_of[i] != dropped;
  return keep;
}

/// The parameters `p` of the whole recording for a fold: the steps `keep` holds, and the
/// pointings without that of roll group `dropped`.
detail::GeneralParameters fold_parameters(const detail::GeneralParameters& p, const std::vector<bool>& keep,
                                          int dropped) {
  detail::GeneralParameters out = p;
  out.phi.clear(), out.q.clear(), out.psi.clear();
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    out.phi.push_back(p.phi[i]), out.q.push_back(p.q[i]), out.psi.push_back(p.psi[i]);
  }
  out.pointing.erase(out.pointing.begin() + dropped);
  return out;
}

/// The folds of `rec`, each started from `whole` (the recording's fit).
std::vector<Fold> make_folds(const Recording& rec, const MlOptions& options, const detail::GeneralParameters& whole) {
  const auto groups = roll_groups(rec);
  const std::vector<int> group_of = group_of_steps(rec, groups, options.coverage);
  std::vector<Fold> folds;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::vector<bool> keep = fold_steps(rec, group_of, static_cast<int>(g));
    folds.push_back({groups[g], subset(rec, keep),
                     fold_parameters(whole, keep, static_cast<int>(g))});
  }
  return folds;
}

/// The pointing spread (deg) of a fold's held-out roll group under a calibration fitted to the
/// fold with `candidate`, started from the fold's start with the noise `sigma`: the shots of the
/// group as a survey would see them (gravity from the accelerometer, the field the mean of the
/// magnetometers, core/pointing.hpp). `solution` gets the fit's parameters.
double held_out_spread(const Recording& rec, const MlOptions& options, const Candidate& candidate, const Fold& fold,
                       const std::vector<double>& sigma, detail::GeneralParameters& solution) {
  MlOptions fit_options = options;
  fit_options.compute_covariance = false;
  if (!candidate.robust) fit_options.huber_sigma = 0.0;
  const bool warm = fold.train.steps.size() > kFreshFoldShots;
  GeneralFit trained = fit_general(fold.train, fit_options, candidate, warm ? &fold.start : nullptr, &sigma);
  solution = trained.model->parameters();
  const Calibration cal = general_result(*trained.model, trained.fit, fold.train, fit_options);
  const std::size_t acc = rec.accelerometer();
  const auto mags = rec.magnetometers();
  std::vector<Eigen::Vector3d> pointing;
  for (const auto& s : rec.steps) {
    if (s.rotation != StepKind::Roll || s.group != fold.group) continue;
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (auto k : mags) b += cal.triads[k].to_housing(s.readings[k]);
    pointing.push_back(pointing_in_nav(cal.triads[acc].to_housing(s.readings[acc]), b));
  }
  return pointing_spread_deg(pointing);
}

/// The held-out pointing spread (deg) of every fold, and each fold's solution. The folds are
/// fitted at once, one thread each: each fold's fit is single-threaded below
/// kParallelResidualBlocks (solver.cpp) and independent of the others, so the result is the
/// same as one after the other, bit for bit. A fold's error is rethrown here.
std::vector<double> cross_validation_spreads(const Recording& rec, const MlOptions& options, const Candidate& candidate,
                                             const std::vector<Fold>& folds, const std::vector<double>& sigma,
                                             std::vector<detail::GeneralParameters>& solutions) {
  solutions.resize(folds.size());
  std::vector<std::future<double>> spreads;
  for (std::size_t g = 0; g < folds.size(); ++g)
    spreads.push_back(std::async(std::launch::async, [&, g] {
      return held_out_spread(rec, options, candidate, folds[g], sigma, solutions[g]);
    }));
  std::vector<double> out;
  for (auto& s : spreads) out.push_back(s.get());
  return out;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

/// True when `trial` beats `base` out of sample: the mean held-out spread lower by at least
/// kMinHeldOutGain, and every group's lower.
bool clearly_better(const std::vector<double>& trial, const std::vector<double>& base, int changes = 1) {
  for (std::size_t g = 0; g < trial.size(); ++g)
    if (!(trial[g] < base[g])) return false;
  return mean(trial) < std::pow(1.0 - kMinHeldOutGain, changes) * mean(base);
}

/// The candidates one change away from `c`: one triad's Legendre degree (1 …
/// kMaxNonlinearDegree) or its cross-coupling (none, +xy, +xz) changed, or the loss switched
/// (robust or least squares). A cross-coupling is a second-order term like P2 and is only tried
/// on a triad that already has P2 (and goes with it): a triad the data show linear is not
/// offered one, so the search over a linear unit is the Legendre search and the loss alone.
/// With `static_shots` (and turns), one triad's static shots' own offset given or taken away.
std::vector<Candidate> neighbours(const Candidate& c, bool static_shots) {
  std::vector<Candidate> out;
  const std::vector<NonlinearShape>& shape = c.shape;
  for (std::size_t k = 0; k < shape.size(); ++k) {
    for (int d = 1; d <= kMaxNonlinearDegree; ++d)
      if (d != shape[k].degree) {
        out.push_back(c), out.back().shape[k].degree = d;
        if (d < 2) out.back().shape[k].cross = 0;
      }
    if (shape[k].degree >= 2)
      for (int x = 0; x <= 2; ++x)
        if (x != shape[k].cross) out.push_back(c), out.back().shape[k].cross = x;
  }
  out.push_back(c), out.back().robust = !c.robust;
  if (static_shots)
    for (std::size_t k = 0; k < shape.size(); ++k) {
      out.push_back(c);
      out.back().static_offset[k] = !out.back().static_offset[k];
    }
  return out;
}

/// The candidates one change away from `next` (itself one change from `c`) that are two changes
/// from `c`: neither `c` nor one of its neighbours.
std::vector<Candidate> two_changes(const Candidate& c, const Candidate& next, bool static_shots) {
  const std::vector<Candidate> one = neighbours(c, static_shots);
  std::vector<Candidate> out;
  for (const auto& t : neighbours(next, static_shots))
    if (t != c && std::find(one.begin(), one.end(), t) == one.end()) out.push_back(t);
  return out;
}

/// False when a fit's scalar matrices put an axis' sensitivity where no sensor's is (outside
/// kMinSensitivity … kMaxSensitivity, core/sensor_model.hpp: an axis in µT among nT): such a
/// recording is refused once calibrated, and searching it for terms only costs time (a fold per candidate).
bool plausible_scalars(const detail::GeneralParameters& p, bool scalar) {
  if (!scalar) return true;
  for (const auto& k : p.K) {
    const Eigen::Matrix3d K = scalar_matrix(k.data());
    for (int a = 0; a < 3; ++a)
      if (!(K(a, a) >= kMinSensitivity && K(a, a) <= kMaxSensitivity)) return false;
  }
  return true;
}

/// False when a fold's fit needs a non-linear coefficient no sensor has (beyond
/// kMaxNonlinearCoefficient of the field, core/nonlinearity.hpp): the terms then fit something
/// the recording does not determine (too few shots for the degree), and the candidate is not taken.
bool plausible_terms(const std::vector<detail::GeneralParameters>& solutions) {
  for (const auto& p : solutions)
    for (const auto& coefficients : p.nl)
      for (double c : coefficients)
        if (!(std::abs(c) <= kMaxNonlinearCoefficient)) return false;
  return true;
}

/// The χ² (3 degrees of freedom) beyond which a static offset is taken as determined: its
/// 99.9 % point, so that a unit whose static shots share the turns' offset is given one by
/// chance in a thousand.
constexpr double kStaticOffsetChi2 = 16.27;

/// True when every static offset `trial` gives and `base` has not lies apart from the turns'
/// offset beyond its noise, in a fit of the whole recording with `trial`: |Δo|² / σ_Δ² beyond
/// kStaticOffsetChi2, with σ_Δ = σ √(1/n_static + 1/n_turns) per axis (σ the triad's fitted
/// noise per step; the two offsets each the mean of their own shots). A fold alone (one roll
/// group) leaves the offset along the roll axis barely determined, and two roll groups' held-out
/// spreads can favour by chance an offset that is not there.
bool static_offsets_determined(const Recording& rec, const MlOptions& options, const Candidate& trial,
                               const Candidate& base) {
  std::vector<std::size_t> given;
  for (std::size_t k = 0; k < trial.static_offset.size(); ++k)
    if (trial.static_offset[k] && !base.static_offset[k]) given.push_back(k);
  if (given.empty()) return true;
  MlOptions fit_options = options;
  fit_options.compute_covariance = false;
  const GeneralFit f = fit_general(rec, fit_options, trial);
  const auto statics = static_cast<double>(
      std::count_if(rec.steps.begin(), rec.steps.end(), [](const Step& s) { return s.rotation == StepKind::Static; }));
  const double turns = static_cast<double>(rec.steps.size()) - statics;
  const detail::GeneralParameters& p = f.model->parameters();
  for (std::size_t k : given) {
    const Eigen::Vector3d d = Eigen::Vector3d(p.static_offsets[k].data()) - Eigen::Vector3d(p.offsets[k].data());
    const double sigma_d = f.fit.sigma[k] * std::sqrt(1.0 / statics + 1.0 / turns);
    if (!(d.squaredNorm() > kStaticOffsetChi2 * sigma_d * sigma_d)) return false;
  }
  return true;
}

/// The terms given by the options, by triad name; empty when the search is to choose them.
std::vector<NonlinearShape> given_shapes(const Recording& rec, const MlOptions& options) {
  std::vector<NonlinearShape> shape(rec.triads.size());
  for (const auto& named : options.nonlinear_shape) {
    const std::string& name = named.first;  // not a structured binding: a lambda captures it (clang 14)
    const auto it = std::find_if(rec.triads.begin(), rec.triads.end(), [&](const Triad& t) { return t.name == name; });
    if (it == rec.triads.end()) throw ArgumentError("non-linear terms for " + name + ": the recording has no such triad");
    shape[static_cast<std::size_t>(it - rec.triads.begin())] = named.second;
  }
  return shape;
}

/// Each triad's non-linear terms, the loss and the static shots' own offsets, chosen by
/// leave-one-roll-group-out cross-validation of the pointing spread: from all linear and
/// robust, the single change (neighbours) that lowers the held-out spread most, by at least
/// kMinHeldOutGain, with no fold needing a coefficient no sensor has (plausible_terms) and every
/// static offset it gives determined (static_offsets_determined), is taken, and again until none
/// does. Then, on a recording whose folds start fresh (at most kFreshFoldShots steps), one step
/// further along the best single change of that round: a change two away from the current
/// candidate is taken when it lowers the held-out spread by twice the gain ((1 − gain)²), and
/// the search goes on from it; two changes that only help together (the static shots' offsets of
/// both triads, a term that needs the other loss) are found so, at the cost of one more round.
/// The whole recording is fitted once (linear, robust): every fold's fit starts from its
/// solution with its noise, and then from the fold's solution of the last candidate taken, so
/// that the cost per candidate is a few solver steps and grows linearly with the recording.
/// Needs two roll groups (else linear and robust); a fold that cannot be fitted (the other steps
/// alone leave the calibration undetermined) ends the search where it stands. `whole` gets the
/// whole recording's fit where one was made (linear, robust).
Candidate choose_candidate(const Recording& rec, const MlOptions& options, std::optional<GeneralFit>& whole_fit) {
  Candidate c = linear_candidate(rec, options);
  if (!options.nonlinear_shape.empty()) {
    c.shape = given_shapes(rec, options);
    return c;
  }
  if (!options.nonlinear_auto || roll_groups(rec).size() < 2) return c;
  try {
    MlOptions whole_options = options;
    whole_options.compute_covariance = false;
    whole_fit = fit_general(rec, whole_options, c);
    const GeneralFit& whole = *whole_fit;
    if (!plausible_scalars(whole.model->parameters(), whole.model->scalar())) return c;
    std::vector<Fold> folds = make_folds(rec, options, whole.model->parameters());
    std::vector<detail::GeneralParameters> solutions;
    std::vector<double> best = cross_validation_spreads(rec, options, c, folds, whole.fit.sigma, solutions);
    for (std::size_t g = 0; g < folds.size(); ++g) folds[g].start = solutions[g];
    const bool static_shots = has_static_shots(rec);
    const bool small = rec.steps.size() <= kFreshFoldShots;
    bool pairs = false;
    std::optional<Candidate> nearest;  // the single change of the lowest held-out spread
    double nearest_mean = 0.0;
    for (;;) {
      std::optional<Candidate> pick;
      std::vector<double> pick_spreads = best;
      std::vector<detail::GeneralParameters> pick_solutions;
      const std::vector<Candidate> trials = pairs ? two_changes(c, *nearest, static_shots) : neighbours(c, static_shots);
      for (const auto& trial : trials) {
        if (!trial.robust && options.huber_sigma <= 0) continue;  // least squares is all there is
        const std::vector<double> spreads = cross_validation_spreads(rec, options, trial, folds, whole.fit.sigma, solutions);
        const bool plausible = plausible_terms(solutions);
        if (!pairs && plausible && (!nearest || mean(spreads) < nearest_mean)) nearest = trial, nearest_mean = mean(spreads);
        if (clearly_better(spreads, best, pairs ? 2 : 1) && plausible &&
            (!pick || mean(spreads) < mean(pick_spreads)) && static_offsets_determined(rec, options, trial, c))
          pick = trial, pick_spreads = spreads, pick_solutions = solutions;
      }
      if (!pick && !pairs && small && nearest) {
        pairs = true;  // no single change: try two at once
        continue;
      }
      if (!pick) break;
      pairs = false;
      nearest.reset();
      c = *pick;
      best = pick_spreads;
      for (std::size_t g = 0; g < folds.size(); ++g) folds[g].start = pick_solutions[g];
    }
  } catch (const Interrupted&) {
    throw;
  } catch (const Error&) {
    // A fold the general model cannot fit: cross-validation says no more.
  }
  return c;
}

/// Copies each non-linear triad's coefficients and, from the covariance columns, their σ.
void add_nonlinearities(Calibration& cal, const detail::GeneralProblem& model,
                        const std::vector<detail::Column>* columns, const Eigen::MatrixXd* cov) {
  const detail::GeneralParameters& p = model.parameters();
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    const NonlinearShape sh = model.nonlinear_shape(k);
    if (sh.linear()) continue;
    AxisNonlinearity nl;
    nl.shape = sh;
    nl.scale = p.nl_scale[k];
    nl.coefficients = p.nl[k];
    if (columns && cov)
      for (std::size_t c = 0; c < columns->size(); ++c) {
        const ParameterId& id = (*columns)[c].id;
        if (id.quantity == Quantity::Nonlinearity && id.owner == static_cast<int>(k))
          nl.sigma[static_cast<std::size_t>(id.component)] =
              std::sqrt(std::max((*cov)(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(c)), 0.0));
      }
    cal.triads[k].nonlinearity = nl;
  }
}

/// The calibration of a solved general model.

/// A triad whose axes lie beyond this from orthogonal (deg) is flagged: a sensor's own axes are
/// orthogonal to a fraction of a degree (the paper's Table 1: 0.2–0.6°), so a few degrees is a
/// mounting, a recording or a sign error rather than the sensor.
constexpr double kLargeNonOrthogonalityDeg = 3.0;

void flag_non_orthogonality(Calibration& cal) {
  for (const auto& t : cal.triads) {
    if (!t.scalar_K) continue;
    const Eigen::Vector3d n = t.non_orthogonality_deg();
    Eigen::Index worst = 0;
    if (n.cwiseAbs().maxCoeff(&worst) <= kLargeNonOrthogonalityDeg) continue;
    static constexpr const char* kPairs[] = {"xy", "xz", "yz"};
    cal.flags.push_back({FlagCode::LargeNonOrthogonality,
                         fmt::format("{}: its {} axes are {:.2f}° from orthogonal (beyond {:g}°): a sensor's own are "
                                     "within a fraction of a degree; check its mounting and the recording",
                                     t.triad.name, kPairs[worst], n[worst], kLargeNonOrthogonalityDeg)});
  }
}

/// Each triad whose static shots have an offset of their own: that offset, and the flag of how
/// far it lies from the turns' (the calibration's).
void flag_static_offsets(Calibration& cal, const detail::GeneralProblem& model) {
  for (std::size_t k = 0; k < cal.triads.size(); ++k) {
    if (!model.static_offset(k)) continue;
    cal.triads[k].static_offset = Eigen::Vector3d(model.parameters().static_offsets[k].data());
    const Eigen::Vector3d d = *cal.triads[k].static_offset - cal.triads[k].offset;
    cal.flags.push_back({FlagCode::StaticOffsetApart,
                         fmt::format("{}: the static shots' offset lies [{:.0f}, {:.0f}, {:.0f}] {} ({:.0f} {}) from the turns': "
                                     "the held-out roll groups are predicted better with one of their own (a field that "
                                     "turns with the unit in one phase only: a magnetised fixture, or an offset that "
                                     "moved); the calibration's offset is the turns'",
                                     cal.triads[k].triad.name, d[0], d[1], d[2], cal.triads[k].triad.unit(), d.norm(),
                                     cal.triads[k].triad.unit())});
  }
}

Calibration general_result(detail::GeneralProblem& model, const detail::RobustFit& fit, const Recording& rec,
                           const MlOptions& options) {
  const detail::GeneralParameters& p = model.parameters();
  const std::size_t ns = rec.steps.size();
  Calibration cal;
  cal.method = Method::Ml;
  cal.model = Model::General;
  cal.roll_reference = model.has_azimuth() ? RollReference::Housing : RollReference::Accelerometer;
  cal.solver = detail::solver_summary(fit, model.num_residuals(), model.num_parameters());
  const auto norms = model.step_residual_norms();
  for (std::size_t k = 0; k < rec.triads.size(); ++k) {
    double ss = 0;
    for (std::size_t i = 0; i < ns; ++i) ss += norms[i][k] * norms[i][k];
    const double rms = fit.sigma[k] * std::sqrt(ss / (3.0 * static_cast<double>(ns)));
    cal.triads.push_back(detail::triad_result(rec.triads[k], p.angles[k].data(), p.offsets[k].data(),
                                              p.fields[k].data(), rms, fit.sigma[k]));
    if (model.scalar()) cal.triads.back().scalar_K = scalar_matrix(p.K[k].data());
  }
  flag_non_orthogonality(cal);
  if (model.has_azimuth() && options.estimate_tilt) cal.tilt_deg = turntable_axis_deg({p.tilt[0], p.tilt[1]});

  if (options.compute_covariance) {
    const detail::GlobalCovariance cov = detail::global_covariance(model);
    detail::assign_triad_covariances(cal, cov.covariance, cov.columns, model.scalar());
    add_observability(cal, rec, model, cov.columns, &cov.covariance, options);
    add_nonlinearities(cal, model, &cov.columns, &cov.covariance);
  } else {
    add_observability(cal, rec, model, {}, nullptr, options);
    add_nonlinearities(cal, model, nullptr, nullptr);
  }

  // Per step: the fitted angle, the robust weight and the outliers, named.
  std::vector<std::optional<double>> fitted(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    if (rec.steps[i].rotation == StepKind::Roll) fitted[i] = rad2deg(wrap_pi(p.phi[i]));
    if (rec.steps[i].rotation == StepKind::Azimuth) fitted[i] = rad2deg(wrap_pi(p.psi[i]));
  }
  detail::add_step_fits(cal, rec, norms, fitted, options.huber_sigma, fit.rejected);
  return cal;
}

/// A roll group's pointing moved beyond this many of its σ by the terms chosen is a move the
/// held-out spread cannot see: it scores the shots' scatter within each group, not where the
/// group as a whole points.
constexpr double kGroupMoveSigma = 3.0;

/// How far each roll group's pointing moved from the linear fit `lin` to the chosen `ch` (rad)
/// and that move's σ (the chosen fit's pointing σ from `cal`'s observability).
struct GroupMove {
  std::string group;
  double move_rad = 0.0, sigma_rad = 0.0;
};
std::vector<GroupMove> group_moves(const Recording& rec, const detail::GeneralParameters& lin,
                                   const detail::GeneralParameters& ch, const Calibration& cal) {
  std::vector<GroupMove> out;
  const auto groups = roll_groups(rec);
  for (std::size_t g = 0; g < groups.size() && g < lin.pointing.size() && g < ch.pointing.size(); ++g) {
    double s_theta = 0, s_psi = 0;
    for (const auto& o : cal.observability)
      if (o.parameter.quantity == Quantity::Pointing && o.parameter.owner == static_cast<int>(g))
        (o.parameter.component == 0 ? s_theta : s_psi) = o.sigma;
    const double c = std::cos(ch.pointing[g][0]);
    GroupMove m;
    m.group = groups[g];
    m.move_rad = std::hypot(wrap_pi(ch.pointing[g][0] - lin.pointing[g][0]), c * wrap_pi(ch.pointing[g][1] - lin.pointing[g][1]));
    m.sigma_rad = std::hypot(s_theta, c * s_psi);
    out.push_back(m);
  }
  return out;
}

/// Σ over steps and triads of the whitened squared residuals of `model`, in the noise `unit`
/// (per triad): two fits compared on one scale.
double chi2_in(detail::GeneralProblem& model, const std::vector<double>& sigma, const std::vector<double>& unit) {
  double sum = 0.0;
  for (const auto& step : model.step_residual_norms())
    for (std::size_t k = 0; k < step.size(); ++k) sum += std::pow(step[k] * sigma[k] / unit[k], 2);
  return sum;
}

/// Whether the whole recording supports the chosen terms over the linear fit: the drop of χ²
/// (both in the chosen fit's noise) beyond χ²'s 99.9 % quantile for the parameters added
/// (Wilson–Hilferty).
bool whole_recording_supports(GeneralFit& linear, GeneralFit& chosen) {
  const double added = static_cast<double>(chosen.model->num_parameters()) -
                       static_cast<double>(linear.model->num_parameters());
  if (added <= 0) return true;
  const double drop = chi2_in(*linear.model, linear.fit.sigma, chosen.fit.sigma) -
                      chi2_in(*chosen.model, chosen.fit.sigma, chosen.fit.sigma);
  const double h = 2.0 / (9.0 * added);
  const double quantile = added * std::pow(1.0 - h + 3.0902 * std::sqrt(h), 3);
  return drop > quantile;
}

}  // namespace

bool uses_general_model(const Recording& rec, const MlOptions& o) {
  return scalar_on(rec, o) || has_static_shots(rec) || roll_groups(rec).size() > 1;
}

namespace {

/// The terms chosen against the linear fit: a roll group's pointing moved beyond kGroupMoveSigma
/// is flagged with its size; where the whole recording does not support the terms either
/// (whole_recording_supports), the linear calibration is the result, flagged.
void check_group_moves(const Recording& rec, const MlOptions& options, GeneralFit& linear, GeneralFit& chosen,
                       Calibration& cal) {
  std::vector<std::string> moved;
  for (const auto& m : group_moves(rec, linear.model->parameters(), chosen.model->parameters(), cal))
    if (m.sigma_rad > 0 && m.move_rad > kGroupMoveSigma * m.sigma_rad)
      moved.push_back(fmt::format("{} {:.3f}° ({:.0f}σ)", m.group, rad2deg(m.move_rad), m.move_rad / m.sigma_rad));
  if (moved.empty()) return;
  if (whole_recording_supports(linear, chosen)) {
    cal.flags.push_back({FlagCode::GroupDirectionMoved,
                         fmt::format("the terms chosen move roll group {} from the linear fit's pointing: a bias common "
                                     "to a group, which the held-out spread cannot see; the whole recording supports "
                                     "the terms",
                                     fmt::join(moved, ", "))});
    return;
  }
  const Candidate lin = linear_candidate(rec, options);
  GeneralFit refit = fit_general(rec, options, lin);
  MlOptions o = options;
  if (!lin.robust) o.huber_sigma = 0.0;
  std::vector<QualityFlag> kept;
  for (auto& f : cal.flags)
    if (f.code == FlagCode::ScalarStartSphere || f.code == FlagCode::RollRelativeToAccelerometer) kept.push_back(f);
  cal = general_result(*refit.model, refit.fit, rec, o);
  cal.flags.insert(cal.flags.begin(), kept.begin(), kept.end());
  cal.flags.push_back({FlagCode::TermsNotSupported,
                       fmt::format("the terms the held-out spread chose moved roll group {} and the whole recording "
                                   "does not support them: the linear calibration is kept",
                                   fmt::join(moved, ", "))});
  detail::flag_convergence(cal, refit.fit.summary);
}

}  // namespace

Calibration calibrate_general(const Recording& rec, const MlOptions& options) {
  options.validate();
  check_readings(rec, options.coverage.limits);
  std::optional<GeneralFit> whole;
  const Candidate candidate = choose_candidate(rec, options, whole);
  MlOptions final_options = options;
  if (!candidate.robust) final_options.huber_sigma = 0.0;
  // The search's own first fit is the result when it changed nothing.
  const bool unchanged = candidate == linear_candidate(rec, options);
  GeneralFit chosen = whole && unchanged ? std::move(*whole) : fit_general(rec, options, candidate);
  const detail::GeneralStart& start = chosen.start;
  Calibration cal = general_result(*chosen.model, chosen.fit, rec, final_options);
  const detail::RobustFit& fit = chosen.fit;
  // These two flags come first: they say how to read the rest.
  std::vector<QualityFlag> flags;
  if (!start.sphere_starts.empty())
    flags.emplace_back(FlagCode::ScalarStartSphere,
                       fmt::format("the shots of {} do not span an ellipsoid; the scalar fit started from a sphere",
                                   fmt::join(start.sphere_starts, ", ")));
  if (cal.roll_reference == RollReference::Accelerometer)
    flags.emplace_back(FlagCode::RollRelativeToAccelerometer,
                       "no azimuth turn: the roll misalignments are relative to the accelerometer (its roll is 0 by "
                       "definition)");
  for (auto& f : cal.flags) flags.push_back(std::move(f));
  cal.flags = std::move(flags);
  if (candidate.robust != (options.huber_sigma > 0))
    cal.flags.push_back({FlagCode::RobustLossOff,
                         fmt::format("the robust loss (Huber at {:g}σ) was set aside: least squares predicts the held-out "
                                     "roll groups better, so the largest residuals are systematic, not outliers",
                                     options.huber_sigma)});
  flag_static_offsets(cal, *chosen.model);
  detail::flag_convergence(cal, fit.summary);
  if (!unchanged && whole && options.compute_covariance) check_group_moves(rec, options, *whole, chosen, cal);
  return cal;
}

}  // namespace hddcal
