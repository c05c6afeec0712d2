#include "usvs/ObjectShape.h"

#include <cmath>
#include <complex>

namespace usvs {

ObjectShape::ObjectShape(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m,
                         const Eigen::Matrix3d& wRo, double bound_scale)
    : axes_(semi_axes_m), wRo_(wRo), center_(center_m), bound_scale_(bound_scale) {
  Eigen::Isometry3d wMo = Eigen::Isometry3d::Identity();
  wMo.linear() = wRo;
  wMo.translation() = center_m;
  oMw_ = wMo.inverse();
}

std::vector<MirrorPlane> ObjectShape::mirrorPlanes() const {
  std::vector<MirrorPlane> planes;
  for (int axis = 0; axis < 3; ++axis)
    if (symmetricIn(axis)) planes.push_back({center_, wRo_.col(axis)});
  return planes;
}

Eigen::Vector3d ObjectShape::normal(const Eigen::Vector3d& wP) const {
  constexpr double h = 1e-6;
  Eigen::Vector3d g;
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d d = Eigen::Vector3d::Unit(a) * h;
    g(a) = (F(wP + d) - F(wP - d)) / (2 * h);
  }
  const double norm = g.norm();
  return norm > 0 ? Eigen::Vector3d(g / norm) : Eigen::Vector3d::Zero();
}

Eigen::AlignedBox3d ObjectShape::bounds() const {
  // The object lies inside the box of semi-axes bound_scale·(a, b, c) in its own frame.
  const Eigen::Vector3d half = (wRo_.cwiseAbs() * axes_) * bound_scale_;
  return Eigen::AlignedBox3d(center_ - half, center_ + half);
}

EllipsoidShape::EllipsoidShape(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m,
                               const Eigen::Matrix3d& wRo)
    : ObjectShape(center_m, semi_axes_m, wRo, 1.0), ellipsoid_(center_m, semi_axes_m, wRo) {}

double EllipsoidShape::Fo(const Eigen::Vector3d& oP) const { return oP.cwiseQuotient(semiAxes()).squaredNorm() - 1.0; }

bool EllipsoidShape::symmetricIn(int) const { return true; }

EggShape::EggShape(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m, const Eigen::Matrix3d& wRo,
                   double k)
    // Inside, (y'/b)² + (z'/c)² < (1 − t²)(1 + k t)² with |t| = |x'/a| < 1, and (1 + k t)² ≤ (1 + |k|)².
    : ObjectShape(center_m, semi_axes_m, wRo, 1.0 + std::abs(k)), k_(k) {}

double EggShape::Fo(const Eigen::Vector3d& oP) const {
  const Eigen::Vector3d q = oP.cwiseQuotient(semiAxes());
  const double t = q.x();
  const double profile = (1.0 - t * t) * (1.0 + k_ * t) * (1.0 + k_ * t);
  return q.y() * q.y() + q.z() * q.z() - profile;
}

bool EggShape::symmetricIn(int axis) const { return axis != 0; }

LobedShape::LobedShape(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m, const Eigen::Matrix3d& wRo,
                       int lobes, double amplitude)
    // Re((x + iy)ⁿ) of a unit direction lies in [−1, 1], so r < r_ellipsoid · (1 + amplitude).
    : ObjectShape(center_m, semi_axes_m, wRo, 1.0 + amplitude), lobes_(lobes), amplitude_(amplitude) {}

double LobedShape::Fo(const Eigen::Vector3d& oP) const {
  const double r = oP.norm();
  if (r == 0.0) return -1.0;
  const Eigen::Vector3d d = oP / r;
  const double r_ellipsoid = 1.0 / d.cwiseQuotient(semiAxes()).norm();
  const double lobe = std::pow(std::complex<double>(d.x(), d.y()), lobes_).real();
  return r / (r_ellipsoid * (1.0 + amplitude_ * lobe)) - 1.0;
}

bool LobedShape::symmetricIn(int axis) const { return axis != 0 || lobes_ % 2 == 0; }

std::unique_ptr<ObjectShape> makeObject(const ObjectConfig& c) {
  const Eigen::Matrix3d wRo = rotationOf(c.rotation_rad);
  if (c.shape == ShapeKind::ellipsoid) return std::make_unique<EllipsoidShape>(c.center_m, c.semi_axes_m, wRo);
  if (c.shape == ShapeKind::egg) return std::make_unique<EggShape>(c.center_m, c.semi_axes_m, wRo, c.egg_k);
  return std::make_unique<LobedShape>(c.center_m, c.semi_axes_m, wRo, c.lobes, c.lobe_amplitude);
}

Ellipsoid makeModelEllipsoid(const ModelConfig& c) {
  return Ellipsoid(c.center_m, c.semi_axes_m, rotationOf(c.rotation_rad));
}

}  // namespace usvs
