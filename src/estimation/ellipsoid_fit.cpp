#include "hddcal/estimation/ellipsoid_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>

#include "hddcal/core/errors.hpp"

namespace hddcal {
namespace {

double fit_rms(const EllipsoidFit& f, const std::vector<Eigen::Vector3d>& m, double radius) {
  const Eigen::Matrix3d Kinv = f.K.inverse();
  double ss = 0;
  for (const auto& v : m) {
    const double e = (Kinv * (v - f.offset)).norm() - radius;
    ss += e * e;
  }
  return std::sqrt(ss / static_cast<double>(m.size()));
}

/// Points centred and scaled for conditioning: p = (m − c) / s.
struct Normalised {
  Eigen::Vector3d c;
  double s;
  std::vector<Eigen::Vector3d> p;
};

Normalised normalise(const std::vector<Eigen::Vector3d>& m) {
  Normalised n{Eigen::Vector3d::Zero(), 0.0, {}};
  for (const auto& v : m) n.c += v;
  n.c /= static_cast<double>(m.size());
  for (const auto& v : m) n.s = std::max(n.s, (v - n.c).norm());
  if (n.s <= 0) n.s = 1;
  for (const auto& v : m) n.p.push_back((v - n.c) / n.s);
  return n;
}

}  // namespace

EllipsoidFit fit_ellipsoid(const std::vector<Eigen::Vector3d>& readings, double radius) {
  if (readings.size() < 9) throw ObservabilityError("ellipsoid fit: needs at least 9 readings over many orientations");
  const Normalised n = normalise(readings);
  const auto N = static_cast<Eigen::Index>(n.p.size());
  // a x² + b y² + c z² + 2d xy + 2e xz + 2f yz + 2g x + 2h y + 2i z = 1
  Eigen::MatrixXd A(N, 9);
  for (Eigen::Index i = 0; i < N; ++i) {
    const auto& p = n.p[static_cast<std::size_t>(i)];
    A.row(i) << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), 2 * p.x() * p.y(), 2 * p.x() * p.z(),
        2 * p.y() * p.z(), 2 * p.x(), 2 * p.y(), 2 * p.z();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& sv = svd.singularValues();
  if (sv(8) < 1e-6 * sv(0))
    throw ObservabilityError("ellipsoid fit: the readings do not span an ellipsoid (too few orientations; "
                             "record static shots over the sphere)");
  const Eigen::VectorXd x = svd.solve(Eigen::VectorXd::Ones(N));
  Eigen::Matrix3d M0;
  M0 << x[0], x[3], x[4], x[3], x[1], x[5], x[4], x[5], x[2];
  const Eigen::Vector3d lin(x[6], x[7], x[8]);
  const Eigen::Vector3d centre = -M0.ldlt().solve(lin);
  const double scale = 1.0 + centre.dot(M0 * centre);
  const Eigen::Matrix3d M = M0 / scale;  // (p − centre)ᵀ M (p − centre) = 1
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  if (scale <= 0 || es.eigenvalues().minCoeff() <= 0)
    throw ObservabilityError("ellipsoid fit: the readings fit no ellipsoid (a hyperboloid); check the data");
  // Back to the readings' scale: m = c + s p, so (m − o)ᵀ (M / s²) (m − o) = 1.
  EllipsoidFit f;
  f.offset = n.c + n.s * centre;
  const Eigen::Matrix3d Minv = M.inverse() * (n.s * n.s);  // = r² K Kᵀ
  const Eigen::Matrix3d L = Minv.llt().matrixL();
  const double r = radius > 0 ? radius : L(0, 0);
  f.K = L / r;
  f.rms = fit_rms(f, readings, r);
  return f;
}

EllipsoidFit fit_sphere(const std::vector<Eigen::Vector3d>& readings, double radius) {
  if (readings.size() < 4) throw ObservabilityError("sphere fit: needs at least 4 readings");
  const Normalised n = normalise(readings);
  const auto N = static_cast<Eigen::Index>(n.p.size());
  // |p|² = 2 cᵀ p + (r² − |c|²)
  Eigen::MatrixXd A(N, 4);
  Eigen::VectorXd b(N);
  for (Eigen::Index i = 0; i < N; ++i) {
    const auto& p = n.p[static_cast<std::size_t>(i)];
    A.row(i) << 2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0;
    b[i] = p.squaredNorm();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 4) throw ObservabilityError("sphere fit: the readings lie on one plane");
  const Eigen::Vector4d x = qr.solve(b);
  EllipsoidFit f;
  const Eigen::Vector3d centre = x.head<3>();
  const double r = n.s * std::sqrt(std::max(x[3] + centre.squaredNorm(), 0.0));
  f.offset = n.c + n.s * centre;
  f.K = Eigen::Matrix3d::Identity() * (radius > 0 ? r / radius : 1.0);
  f.rms = fit_rms(f, readings, radius > 0 ? radius : r);
  return f;
}

}  // namespace hddcal
