#include "hddcal/estimation/field_variation.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unsupported/Eigen/SpecialFunctions>

#include "hddcal/core/calendar_date.hpp"
#include "hddcal/core/errors.hpp"
#include "hddcal/core/rotation.hpp"
#include "hddcal/core/sensor_model.hpp"
#include "hddcal/estimation/step_prediction.hpp"

namespace hddcal {

void FieldVariationOptions::validate() const {
  if (declination_deg && !(std::isfinite(*declination_deg) && std::abs(*declination_deg) <= 180.0))
    throw ArgumentError(fmt::format("the declination {:g}° lies outside −180…180°", *declination_deg));
  if (!(alpha > 0.0 && alpha < 0.5)) throw ArgumentError(fmt::format("the false-alarm rate {:g} lies outside (0, 0.5)", alpha));
}

namespace {

/// The steps' UTC times; ArgumentError naming the first step without one.
std::vector<double> step_times(const Recording& rec) {
  std::vector<double> t;
  for (const Step& s : rec.steps) {
    if (!s.time_utc_s)
      throw ArgumentError(fmt::format("{}: step {} of the {} rotation{} has no time: a base station needs each step's "
                                      "time_utc (or time_s with a start)",
                                      rec.source, s.index, to_string(s.rotation), s.line ? fmt::format(" (line {})", s.line) : ""));
    t.push_back(*s.time_utc_s);
  }
  return t;
}

/// The direction of the base station's own horizontal field at `t_s` (rad east of true north):
/// an observatory's declination, or a variation file's baseline turned by its DECBAS.
double record_declination(const BaseStationRecord& b, double t_s) {
  const auto it = std::lower_bound(b.time_s.begin(), b.time_s.end(), t_s);
  for (auto i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, it - b.time_s.begin())); i < b.time_s.size(); ++i)
    if (b.field_NED_nT[i].allFinite() && b.field_NED_nT[i].head<2>().norm() > 1000.0)
      return std::atan2(b.field_NED_nT[i][1], b.field_NED_nT[i][0]);
  throw ArgumentError(fmt::format("{}: no horizontal field from the procedure's start on to take the declination from: "
                                  "give the site's declination",
                                  b.source));
}

/// The change `d` (true north, east, down, nT) in the housing frame of a step whose calibrated
/// readings are `down_H` (the accelerometer) and `field_H` (the magnetometers' mean): the TRIAD
/// frame of the local vertical and magnetic north, turned by the declination `D` (rad).
Eigen::Vector3d change_in_housing(const Eigen::Vector3d& d, const Eigen::Vector3d& down_H, const Eigen::Vector3d& field_H,
                                  double D) {
  const Eigen::Vector3d down = down_H.normalized();
  const Eigen::Vector3d east = down.cross(field_H).normalized();  // D × B = H e_E
  const Eigen::Vector3d north = east.cross(down);
  const double n = d[0] * std::cos(D) + d[1] * std::sin(D), e = -d[0] * std::sin(D) + d[1] * std::cos(D);
  return n * north + e * east + d[2] * down;
}

}  // namespace

namespace {

/// Throws ArgumentError when `b` does not cover t0 … t1.
void check_covers(const BaseStationRecord& b, double t0, double t1) {
  if (b.time_s.empty() || t0 < b.time_s.front() || t1 > b.time_s.back())
    throw ArgumentError(fmt::format("{}: the base station's record ({} … {}) does not cover the recording ({} … {}): "
                                    "give the files of the days it was recorded on",
                                    b.source, b.time_s.empty() ? "empty" : format_iso_utc(b.time_s.front()),
                                    b.time_s.empty() ? "empty" : format_iso_utc(b.time_s.back()), format_iso_utc(t0),
                                    format_iso_utc(t1)));
}

/// Removes a base station's variation from one set of readings (a step, a station).
struct VariationRemover {
  const BaseStationRecord& b;
  double t0 = 0.0, D = 0.0;
  bool vector = true;
  std::size_t acc = 0;
  std::vector<std::size_t> mags;
  const TriadCalibration* a = nullptr;
  std::vector<const TriadCalibration*> m;
  double range = 0.0;

  VariationRemover(const BaseStationRecord& record, const std::vector<Triad>& triads, const Calibration& cal,
                   const FieldVariationOptions& options, double reference_s)
      : b(record), t0(reference_s), vector(record.has_vector()) {
    D = options.declination_deg ? deg2rad(*options.declination_deg) : vector ? record_declination(b, t0) : 0.0;
    for (std::size_t k = 0; k < triads.size(); ++k) {
      if (triads[k].kind == TriadKind::Accelerometer) acc = k, a = &cal.triad(triads[k].name);
      else mags.push_back(k), m.push_back(&cal.triad(triads[k].name));
    }
    if (!a || mags.empty()) throw ArgumentError("removing the field's variation needs an accelerometer and a magnetometer");
  }
  /// The readings at time `t` less the change since t0: m − K C ΔB_H per magnetometer.
  void remove(std::vector<Eigen::Vector3d>& readings, double t) {
    std::vector<Eigen::Vector3d> f_H;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < mags.size(); ++j) f_H.push_back(m[j]->to_housing(readings[mags[j]])), mean += f_H.back();
    const Eigen::Vector3d change = vector ? field_variation_nT(b, t0, t) : Eigen::Vector3d::Zero();
    const double dF = vector ? 0.0 : total_variation_nT(b, t0, t);
    range = std::max(range, vector ? change.norm() : std::abs(dF));
    const Eigen::Vector3d d_H = vector ? change_in_housing(change, a->to_housing(readings[acc]), mean, D) : Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < mags.size(); ++j) {
      const Eigen::Vector3d d = vector ? d_H : Eigen::Vector3d(dF * f_H[j].normalized());
      readings[mags[j]] -= m[j]->correction_matrix().inverse() * d;  // K C δ_H: the reading's change
    }
  }
};

}  // namespace

Recording remove_field_variation(const Recording& rec, const Calibration& cal, const FieldVariationOptions& options,
                                 FieldVariationSummary* summary) {
  options.validate();
  if (!options.base_station) throw ArgumentError("remove_field_variation: no base station");
  const std::vector<double> t = step_times(rec);
  const double t0 = *std::min_element(t.begin(), t.end()), t1 = *std::max_element(t.begin(), t.end());
  check_covers(*options.base_station, t0, t1);
  VariationRemover remover(*options.base_station, rec.triads, cal, options, t0);
  Recording out = rec;
  for (std::size_t i = 0; i < out.steps.size(); ++i) remover.remove(out.steps[i].readings, t[i]);
  if (summary) {
    const BaseStationRecord& b = *options.base_station;
    summary->source = b.source, summary->station = b.code.empty() ? b.station : b.code;
    summary->total_only = !remover.vector, summary->declination_deg = rad2deg(remover.D);
    summary->start_utc_s = t0, summary->duration_s = t1 - t0, summary->range_nT = remover.range;
  }
  return out;
}

SensorLog remove_field_variation(const SensorLog& log, const Calibration& cal, const FieldVariationOptions& options,
                                 double reference_utc_s, double* range_nT) {
  options.validate();
  if (!options.base_station) throw ArgumentError("remove_field_variation: no base station");
  double t0 = reference_utc_s, t1 = reference_utc_s;
  for (const auto& row : log.rows) {
    if (!row.time_utc_s)
      throw ArgumentError(fmt::format("{}: the row of line {} has no time: a base station needs each station's time_utc",
                                      log.source, row.line));
    t0 = std::min(t0, *row.time_utc_s), t1 = std::max(t1, *row.time_utc_s);
  }
  check_covers(*options.base_station, t0, t1);
  VariationRemover remover(*options.base_station, log.triads, cal, options, reference_utc_s);
  SensorLog out = log;
  for (auto& row : out.rows) remover.remove(row.readings, *row.time_utc_s);
  if (range_nT) *range_nT = remover.range;
  return out;
}

namespace {

/// The map W → housing of a fitted roll or azimuth step, applied to `v`.
Eigen::Vector3d to_step_H(const Calibration& cal, const Step& s, double angle_rad, const Eigen::Vector3d& v) {
  if (s.rotation == StepKind::Roll) return roll_field_H(angle_rad, v);
  const Eigen::Vector2d tilt = cal.tilt_deg ? turntable_tilt_rad(*cal.tilt_deg) : Eigen::Vector2d::Zero();
  return azimuth_field_H(angle_rad, tilt[0], tilt[1], v);
}

/// The fit's residuals at its predicted steps, whitened: per step, per triad, x y z.
struct Whitened {
  std::vector<std::size_t> steps;  ///< the steps predicted, in order
  std::vector<double> sigma;       ///< per triad
};

/// The whitened predictions of `cal` at `w.steps` (one vector, w's layout).
Eigen::VectorXd whitened_prediction(const Calibration& cal, const Recording& rec, const Whitened& w) {
  const std::vector<StepPrediction> p = predict_steps(cal, rec);
  const std::size_t n = rec.triads.size();
  Eigen::VectorXd out(static_cast<Eigen::Index>(w.steps.size() * n * 3));
  for (std::size_t q = 0; q < w.steps.size(); ++q)
    for (std::size_t k = 0; k < n; ++k)
      out.segment<3>(static_cast<Eigen::Index>((q * n + k) * 3)) = p[w.steps[q]].reading[k] / w.sigma[k];
  return out;
}

/// The fit's Jacobian at its solution, by differences of its predictions. `global`: every
/// triad's angles, offset and field in W and the turntable's tilt (a column each); `steps`: the
/// step angles, each of which moves its own step's rows alone, so all of them are differenced
/// at once (the column of step q lies in its rows: one vector holds them all). Linear in the
/// steps, in time and memory.
struct FitJacobian {
  Eigen::MatrixXd global;
  Eigen::VectorXd steps;
};

FitJacobian fit_jacobian(const Calibration& cal, const Recording& rec, const Whitened& w, const Eigen::VectorXd& at) {
  std::vector<Eigen::VectorXd> cols;
  Calibration c = cal;
  const auto column = [&](double& x, double h) {
    const double keep = x;
    x += h;
    cols.push_back((whitened_prediction(c, rec, w) - at) / h);
    x = keep;
  };
  for (auto& t : c.triads)
    for (int a = 0; a < 3; ++a) column(t.angles_rad[a], 1e-7), column(t.offset[a], 1e-4), column((*t.field_W)[a], 1e-4);
  if (c.tilt_deg)
    for (int a = 0; a < 2; ++a) column((*c.tilt_deg)[a], 1e-6);
  FitJacobian J;
  J.global.resize(at.size(), static_cast<Eigen::Index>(cols.size()));
  for (std::size_t j = 0; j < cols.size(); ++j) J.global.col(static_cast<Eigen::Index>(j)) = cols[j];
  for (std::size_t i : w.steps) *c.step_fits[i].angle_deg += 1e-6;
  J.steps = (whitened_prediction(c, rec, w) - at) / 1e-6;
  return J;
}

/// `X` with the step angles' columns projected off, step by step (`rows` rows a step).
Eigen::MatrixXd off_the_steps(Eigen::MatrixXd X, const Eigen::VectorXd& steps, Eigen::Index rows) {
  for (Eigen::Index at = 0; at + rows <= X.rows(); at += rows) {
    const Eigen::VectorXd s = steps.segment(at, rows);
    const double n2 = s.squaredNorm();
    if (n2 > 0) X.middleRows(at, rows) -= s * (s.transpose() * X.middleRows(at, rows)) / n2;
  }
  return X;
}

/// The drift's basis at a step: per turn a constant and a slope in time (τ in −1…1 over the
/// procedure), 3 components each in W: 12 columns, the roll turn's first.
Eigen::Matrix<double, 3, 12> drift_basis(StepKind turn, double tau) {
  Eigen::Matrix<double, 3, 12> B = Eigen::Matrix<double, 3, 12>::Zero();
  const int at = turn == StepKind::Roll ? 0 : 6;
  B.block<3, 3>(0, at) = Eigen::Matrix3d::Identity();
  B.block<3, 3>(0, at + 3) = tau * Eigen::Matrix3d::Identity();
  return B;
}

/// The score test for the drift: A's columns projected off the fit's Jacobian J (what the fit
/// absorbs: a field turning about a step's axis is that step's angle, and the azimuth turn's
/// declination change is all of that kind), then r's χ² on what is left, whose degrees of
/// freedom are that part's rank. Under a constant field χ² follows χ² of those degrees. The
/// projection off J = [G S], S one column a step: off S step by step, then off S's complement
/// of G (span J = span S ⊕ span P⊥_S G), linear in the steps.
template <class Size>
std::optional<QualityFlag> drift_test(const Eigen::MatrixXd& A, const Eigen::VectorXd& r, const FitJacobian& fit,
                                      Eigen::Index rows, double alpha, Size size_of) {
  Eigen::MatrixXd G = off_the_steps(fit.global, fit.steps, rows);
  for (Eigen::Index j = 0; j < G.cols(); ++j)
    if (const double norm = G.col(j).norm(); norm > 0) G.col(j) /= norm;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(G);
  qr.setThreshold(1e-9);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(G.rows(), qr.rank());
  const Eigen::MatrixXd As = off_the_steps(A, fit.steps, rows);
  const Eigen::MatrixXd P = As - Q * (Q.transpose() * As);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(P, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const double scale = A.colwise().norm().maxCoeff();
  int dof = 0;
  double chi2 = 0.0;
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(A.cols());  // the drift seen (nT), least norm
  for (Eigen::Index j = 0; j < svd.singularValues().size(); ++j) {
    const double sv = svd.singularValues()[j];
    if (!(sv > 1e-3 * scale)) continue;
    const double c = svd.matrixU().col(j).dot(r);
    chi2 += c * c, theta += svd.matrixV().col(j) * (c / sv), ++dof;
  }
  if (dof == 0) return std::nullopt;
  const double p = Eigen::numext::igammac(0.5 * dof, 0.5 * chi2);
  if (!(p < alpha)) return std::nullopt;
  const auto [size, minutes] = size_of(theta);
  return QualityFlag(FlagCode::FieldVaried,
                     fmt::format("the field varied during the procedure: the residuals follow a drift of the field "
                                 "of {:.0f} nT over the {:.0f} min of the steps (χ² {:.1f} of {} degrees, p {:.2g} below "
                                 "{:g}), beyond what the fit absorbs; a base station's record (--base-station) removes it",
                                 size, minutes, chi2, dof, p, alpha));
}

}  // namespace

std::optional<QualityFlag> field_varied_flag(const Recording& rec, const Calibration& cal, double alpha) {
  if (cal.method != Method::Ml || cal.model != Model::Rotations || rec.steps.size() != cal.step_fits.size()) return std::nullopt;
  Whitened w;
  for (const auto& t : rec.triads) {
    const TriadCalibration* c = cal.find(t.name);
    if (!c || !c->field_W || !(c->noise_sigma > 0)) return std::nullopt;
    w.sigma.push_back(c->noise_sigma);
  }
  std::vector<double> t(rec.steps.size());
  for (std::size_t i = 0; i < rec.steps.size(); ++i) {
    const auto time = rec.steps[i].time_utc_s ? rec.steps[i].time_utc_s : rec.steps[i].time_s;
    if (!time) return std::nullopt;
    t[i] = *time;
    if (rec.steps[i].rotation != StepKind::Static && cal.step_fits[i].angle_deg && cal.step_fits[i].weight >= 1.0) w.steps.push_back(i);
  }
  const double t_lo = *std::min_element(t.begin(), t.end()), t_hi = *std::max_element(t.begin(), t.end());
  if (!(t_hi > t_lo) || w.steps.size() < 8) return std::nullopt;
  Eigen::VectorXd at;
  try {
    at = whitened_prediction(cal, rec, w);
  } catch (const ArgumentError&) {
    return std::nullopt;
  }
  // The residuals r, the drift's design A (magnetometer rows only), both whitened.
  const std::size_t n = rec.triads.size();
  Eigen::VectorXd r(at.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(at.size(), 12);
  const auto tau = [&](std::size_t i) { return 2 * (t[i] - t_lo) / (t_hi - t_lo) - 1; };
  for (std::size_t q = 0; q < w.steps.size(); ++q) {
    const std::size_t i = w.steps[q];
    const double angle = deg2rad(*cal.step_fits[i].angle_deg);
    for (std::size_t k = 0; k < n; ++k) {
      const auto row = static_cast<Eigen::Index>((q * n + k) * 3);
      r.segment<3>(row) = rec.steps[i].readings[k] / w.sigma[k] - at.segment<3>(row);
      if (rec.triads[k].kind != TriadKind::Magnetometer) continue;
      const TriadCalibration& c = cal.triad(rec.triads[k].name);
      const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
      Eigen::Matrix3d G;  // W → sensor reading at this step
      for (int j = 0; j < 3; ++j)
        G.col(j) = sensor_reading(c.angles_rad.data(), zero.data(), to_step_H(cal, rec.steps[i], angle, Eigen::Vector3d::Unit(j)));
      A.middleRows<3>(row) = G * drift_basis(rec.steps[i].rotation, tau(i)) / w.sigma[k];
    }
  }
  return drift_test(A, r, fit_jacobian(cal, rec, w, at), static_cast<Eigen::Index>(n * 3), alpha, [&](const Eigen::VectorXd& theta) {
    double size = 0.0;  // the drift's largest change from the first step, in W (nT)
    const Eigen::Vector3d first = drift_basis(rec.steps[w.steps.front()].rotation, tau(w.steps.front())) * theta;
    for (std::size_t i : w.steps) size = std::max(size, (drift_basis(rec.steps[i].rotation, tau(i)) * theta - first).norm());
    return std::pair{size, (t_hi - t_lo) / 60.0};
  });
}

}  // namespace hddcal
