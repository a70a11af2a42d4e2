// Private to estimation: what the general model's driver (general_calibrator.cpp) and its
// cross-validated search for non-linear terms (term_search.cpp) share: the candidate terms, a
// fit of the general model, and the pieces of the driver the search calls.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimation/general_model.hpp"
#include "estimation/general_start.hpp"
#include "estimation/robust_fit.hpp"
#include "hddcal/core/calibration.hpp"
#include "hddcal/core/recording.hpp"
#include "hddcal/estimation/ml_calibrator.hpp"

namespace hddcal::detail {

/// Whether the fit estimates each triad's scale (K): asked for, or (auto) static shots present.
bool scalar_on(const Recording& rec, const MlOptions& o);

/// Per step its roll group's index (roll steps) or −1; every group must hold enough steps
/// to show its axis (ObservabilityError).
std::vector<int> group_of_steps(const Recording& rec, const std::vector<std::string>& groups,
                                const CoverageOptions& coverage);

/// The calibration of a fitted general model (its triads, covariance, observability, flags).
Calibration general_result(GeneralProblem& model, const RobustFit& fit, const Recording& rec, const MlOptions& options);

/// What the search compares: the non-linear terms, whether the robust loss weighs the shots
/// (least squares otherwise: a systematic non-linearity is then not taken for outliers), and
/// per triad whether the static shots have an offset of their own (GeneralProblem).
struct Candidate {
  std::vector<NonlinearShape> shape;
  bool robust = true;
  std::vector<bool> static_offset;  ///< per triad (as many as `shape`)
  friend bool operator==(const Candidate&, const Candidate&) = default;
};


/// A general model fitted to one recording, with what it refers to.
struct GeneralFit {
  GeneralStart start;
  std::unique_ptr<GeneralProblem> model;
  RobustFit fit;
};

/// Where the search starts, and what it keeps when nothing is clearly better: every triad
/// linear, the loss the options ask for, no static offsets.
Candidate linear_candidate(const Recording& rec, const MlOptions& options);

/// The general model of `rec` as `candidate` has it (its terms, its loss, its static offsets),
/// fitted: from its own start, or from `warm` (the parameters of an earlier fit of these steps)
/// with that fit's noise `sigma` taken as known.
GeneralFit fit_general(const Recording& rec, const MlOptions& options, const Candidate& candidate,
                       const GeneralParameters* warm = nullptr, const std::vector<double>* sigma = nullptr);

/// The candidate terms of `rec` by cross-validation over its roll groups (term_search.cpp);
/// `whole_fit` gets the whole recording's fit where one was made (linear, robust).
Candidate choose_candidate(const Recording& rec, const MlOptions& options, std::optional<GeneralFit>& whole_fit);

}  // namespace hddcal::detail
