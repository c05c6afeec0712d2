#include "usvs/Ellipsoid.h"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "usvs/Pose.h"

namespace usvs {

Moments Ellipse::moments() const {
  const double a = M_PI * A * B;
  const double c = std::cos(theta), s = std::sin(theta);
  const double mu20 = a / 4 * (A * A * c * c + B * B * s * s);
  const double mu02 = a / 4 * (A * A * s * s + B * B * c * c);
  const double mu11 = a / 4 * (A * A - B * B) * s * c;
  const double x = center.x(), y = center.y();
  Moments m;
  m.m00 = a;
  m.m10 = a * x;
  m.m01 = a * y;
  m.m20 = mu20 + a * x * x;
  m.m02 = mu02 + a * y * y;
  m.m11 = mu11 + a * x * y;
  // The centred moments of order 3 of an ellipse vanish (central symmetry).
  m.m30 = 3 * x * mu20 + a * x * x * x;
  m.m21 = 2 * x * mu11 + y * mu20 + a * x * x * y;
  m.m12 = 2 * y * mu11 + x * mu02 + a * x * y * y;
  m.m03 = 3 * y * mu02 + a * y * y * y;
  return m;
}

Eigen::Vector2d Ellipse::point(double t) const {
  const double c = std::cos(theta), s = std::sin(theta);
  const double ex = A * std::cos(t), ey = B * std::sin(t);
  return center + Eigen::Vector2d(c * ex - s * ey, s * ex + c * ey);
}

Ellipsoid::Ellipsoid(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m, const Eigen::Matrix3d& wRo)
    : c_(center_m) {
  const Eigen::Vector3d inv2 = semi_axes_m.cwiseProduct(semi_axes_m).cwiseInverse();
  Q_ = wRo * inv2.asDiagonal() * wRo.transpose();
}

double Ellipsoid::F(const Eigen::Vector3d& wP) const {
  const Eigen::Vector3d d = wP - c_;
  return d.dot(Q_ * d) - 1.0;
}

Eigen::Vector3d Ellipsoid::gradF(const Eigen::Vector3d& wP) const { return 2.0 * Q_ * (wP - c_); }

std::optional<Ellipse> Ellipsoid::section(const vpHomogeneousMatrix& wMp) const {
  // P(x, y) = t + x r1 + y r2; F = pᵀ A2 p + 2 bᵀ p + (dᵀ Q d − 1), p = (x, y), d = t − c.
  const Eigen::Matrix3d R = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d d = toEigen(wMp.getTranslationVector()) - c_;
  const Eigen::Matrix<double, 3, 2> r12 = R.leftCols<2>();
  const Eigen::Matrix2d A2 = r12.transpose() * Q_ * r12;
  const Eigen::Vector2d b = r12.transpose() * Q_ * d;
  const Eigen::Vector2d p0 = -A2.ldlt().solve(b);
  const double k = d.dot(Q_ * d) - 1.0 + b.dot(p0);  // F at the centre p0
  if (!(k < 0)) return std::nullopt;
  // Boundary: (p − p0)ᵀ (A2 / −k) (p − p0) = 1.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(A2 / -k);
  Ellipse e;
  e.center = p0;
  e.A = 1.0 / std::sqrt(eig.eigenvalues()(0));  // smallest eigenvalue: major axis
  e.B = 1.0 / std::sqrt(eig.eigenvalues()(1));
  const Eigen::Vector2d major = eig.eigenvectors().col(0);
  e.theta = wrapAlpha(std::atan2(major.y(), major.x()));
  return e;
}

}  // namespace usvs
