#pragma once
/** \file Ellipsoid.h
 *  An ellipsoid in the world frame: implicit function, surface normal, and its exact
 *  planar cross-section (an ellipse in closed form). Used for the estimated model of
 *  the interaction matrix (../shared/method.md, "Interaction matrix") and as ground truth. */
#include <optional>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

#include "usvs/Moments.h"

namespace usvs {

/** An ellipse in the probe plane: centre (x, y) [m], semi-axes A ≥ B [m], and the angle
 *  θ [rad] of the major axis from the x axis, in (−π/2, π/2]. */
struct Ellipse {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double A = 0, B = 0, theta = 0;

  /** Exact moments: a = πAB, centred second moments (a/4)·R diag(A², B²) Rᵀ. */
  Moments moments() const;
  /** Point at parameter t ∈ [0, 2π) on the boundary [m], counter-clockwise in (x, y). */
  Eigen::Vector2d point(double t) const;
};

/** The ellipsoid F(P) = (P − c)ᵀ Q (P − c) − 1 = 0, Q = R diag(1/a², 1/b², 1/c²) Rᵀ,
 *  with centre c [m] and axes R (columns: the ellipsoid's x', y', z' in the world frame). */
class Ellipsoid {
 public:
  /** \param center_m centre in the world frame [m]
   *  \param semi_axes_m (a, b, c) along the ellipsoid's own x', y', z' [m], all > 0
   *  \param wRo rotation of the ellipsoid axes in the world frame */
  Ellipsoid(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m, const Eigen::Matrix3d& wRo);

  const Eigen::Vector3d& center() const { return c_; }
  const Eigen::Matrix3d& Q() const { return Q_; }
  /** F(P) [dimensionless]: negative inside, zero on the surface. */
  double F(const Eigen::Vector3d& wP) const;
  /** ∇F(P) = 2 Q (P − c) [1/m]. */
  Eigen::Vector3d gradF(const Eigen::Vector3d& wP) const;
  /** Exact cross-section by the image plane z = 0 of the probe at wMp, in probe-plane
   *  coordinates; empty when the plane misses the ellipsoid. */
  std::optional<Ellipse> section(const vpHomogeneousMatrix& wMp) const;

 private:
  Eigen::Vector3d c_;
  Eigen::Matrix3d Q_;
};

}  // namespace usvs
