// The general model's cross-validated search for non-linear terms: which terms, which loss and
// which static offsets the recording supports, judged by the spread of the held-out roll groups
// (choose_candidate); the driver that fits the chosen candidate is general_calibrator.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <future>
#include <optional>

#include "estimation/general_fit.hpp"
#include "estimation/solver.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/pointing.hpp"

namespace hddcal::detail {
namespace {

/// A change of the non-linear terms is taken only when it lowers the mean held-out pointing
/// spread by at least this fraction (and every group's): a term the held-out shots do not
/// clearly support is not fitted, so a linear triad keeps none.
constexpr double kMinHeldOutGain = 0.10;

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
  GeneralParameters start;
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
GeneralParameters fold_parameters(const GeneralParameters& p, const std::vector<bool>& keep,
                                          int dropped) {
  GeneralParameters out = p;
  out.phi.clear(), out.q.clear(), out.psi.clear();
  for (std::size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    out.phi.push_back(p.phi[i]), out.q.push_back(p.q[i]), out.psi.push_back(p.psi[i]);
  }
  out.pointing.erase(out.pointing.begin() + dropped);
  return out;
}

/// The folds of `rec`, each started from `whole` (the recording's fit).
std::vector<Fold> make_folds(const Recording& rec, const MlOptions& options, const GeneralParameters& whole) {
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
                       const std::vector<double>& sigma, GeneralParameters& solution) {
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
                                             std::vector<GeneralParameters>& solutions) {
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
bool plausible_scalars(const GeneralParameters& p, bool scalar) {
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
bool plausible_terms(const std::vector<GeneralParameters>& solutions) {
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
  const GeneralParameters& p = f.model->parameters();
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
}  // namespace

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
    std::vector<GeneralParameters> solutions;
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
      std::vector<GeneralParameters> pick_solutions;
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

}  // namespace hddcal::detail
