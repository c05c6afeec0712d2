#pragma once
/** \file ObjectShape.h
 *  The true object of the simulated volume: an implicit surface F(P) = 0 in the world
 *  frame (F < 0 inside). The ground truth: the controller knows it only through the B-scans,
 *  and through its normals behind L with model.kind ground_truth. */
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "usvs/Config.h"
#include "usvs/Ellipsoid.h"
#include "usvs/MirrorTwins.h"

namespace usvs {

/** A closed, star-shaped object placed in the world by wMo (object axes x', y', z'). */
class ObjectShape {
 public:
  virtual ~ObjectShape() = default;
  /** Implicit function of the world point [m]: < 0 inside, 0 on the surface, > 0 outside. */
  double F(const Eigen::Vector3d& wP) const { return Fo(oMw_ * wP); }
  bool contains(const Eigen::Vector3d& wP) const { return F(wP) < 0.0; }
  /** Unit outward normal ∇F/‖∇F‖ at a world point [m] (central differences, step 1 µm);
   *  zero where the gradient vanishes. */
  Eigen::Vector3d normal(const Eigen::Vector3d& wP) const;
  /** A world-frame box that contains the object [m]. */
  Eigen::AlignedBox3d bounds() const;
  /** An ellipsoid that contains the object: semi-axes bound_scale·(a, b, c) along its own axes
   *  about its centre, where bound_scale bounds the shape's radius over the ellipsoid's of
   *  semi-axes (a, b, c) in every direction. */
  Ellipsoid boundingEllipsoid() const { return Ellipsoid(center_, axes_ * bound_scale_, wRo_); }
  /** The exact ellipsoid when the object is one, to use closed-form sections. */
  virtual const Ellipsoid* ellipsoid() const { return nullptr; }
  /** Its planes of symmetry (world frame): through its centre, normal to those of its axes x', y',
   *  z' whose reversal leaves Fo unchanged. */
  std::vector<MirrorPlane> mirrorPlanes() const;

 protected:
  ObjectShape(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m, const Eigen::Matrix3d& wRo,
              double bound_scale);
  /** Implicit function in the object frame. */
  virtual double Fo(const Eigen::Vector3d& oP) const = 0;
  /** Whether Fo is even in the object coordinate \p axis (0, 1, 2 for x', y', z'). */
  virtual bool symmetricIn(int axis) const = 0;
  const Eigen::Vector3d& semiAxes() const { return axes_; }

 private:
  Eigen::Isometry3d oMw_;
  Eigen::Vector3d axes_;
  Eigen::Matrix3d wRo_;
  Eigen::Vector3d center_;
  double bound_scale_;
};

/** (x'/a)² + (y'/b)² + (z'/c)² ≤ 1. */
class EllipsoidShape : public ObjectShape {
 public:
  EllipsoidShape(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m, const Eigen::Matrix3d& wRo);
  const Ellipsoid* ellipsoid() const override { return &ellipsoid_; }

 protected:
  double Fo(const Eigen::Vector3d& oP) const override;
  bool symmetricIn(int axis) const override;  ///< every axis

 private:
  Ellipsoid ellipsoid_;
};

/** The egg of the contract: (y'/b)² + (z'/c)² ≤ (1 − (x'/a)²)(1 + k·x'/a)². */
class EggShape : public ObjectShape {
 public:
  EggShape(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m, const Eigen::Matrix3d& wRo, double k);

 protected:
  double Fo(const Eigen::Vector3d& oP) const override;
  bool symmetricIn(int axis) const override;  ///< y' and z' (the egg's x' profile is not even)

 private:
  double k_;
};

/** A heart-like lobed object, star-shaped about its centre: the ellipsoid's radius along
 *  each unit direction d, modulated as r(d) = r_ellipsoid(d)·(1 + A·Re((dx + i·dy)^n)),
 *  n lobes around z' with relative amplitude A; F = |P'|/r(d) − 1. */
class LobedShape : public ObjectShape {
 public:
  LobedShape(const Eigen::Vector3d& center_m, const Eigen::Vector3d& semi_axes_m, const Eigen::Matrix3d& wRo, int lobes,
             double amplitude);

 protected:
  double Fo(const Eigen::Vector3d& oP) const override;
  bool symmetricIn(int axis) const
      override;  ///< y' and z', and x' for an even number of lobes (Re((x + iy)^n) is even in y, and in x for even n)

 private:
  int lobes_;
  double amplitude_;
};

/** The true object that the config describes. */
std::unique_ptr<ObjectShape> makeObject(const ObjectConfig& config);

/** The estimated ellipsoid model of the config (model.kind ellipsoid). */
Ellipsoid makeModelEllipsoid(const ModelConfig& config);

}  // namespace usvs
