#pragma once
/** \file SurfaceNormalModel.h
 *  Where the interaction matrix takes the organ's surface normals from
 *  (../shared/method.md, "Interaction matrix"): an estimated model, never the true object. */
#include <cstddef>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

#include "usvs/Ellipsoid.h"
#include "usvs/MirrorTwins.h"

namespace usvs {

/** A source of unit surface normals at the points of the segmented contour. */
class SurfaceNormalModel {
 public:
  virtual ~SurfaceNormalModel() = default;
  /** The unit surface normal n (world frame, dimensionless) at contour point \p index,
   *  whose position lifted to the world frame is \p wP [m]. Its sign is irrelevant
   *  (the interaction matrix is even in n). The zero vector when the model has no
   *  normal there; the interaction matrix then treats the point as grazing. */
  virtual Eigen::Vector3d normal(const Eigen::Vector3d& wP, std::size_t index) const = 0;
  /** Takes a new frame's contour (probe plane [m]) and the probe pose wMp, before L is
   *  computed from it. A fixed model ignores it; an estimator learns from it. */
  virtual void update(const std::vector<Eigen::Vector2d>& contour_xy, const vpHomogeneousMatrix& wMp) {
    (void)contour_xy;
    (void)wMp;
  }
  /** Forgets what was learned (the tracker restarted cold). */
  virtual void reset() {}
  /** Contour points whose normal is a documented fallback rather than the model's. */
  virtual std::size_t fallbackCount() const { return 0; }
  /** The model's planes of symmetry (world frame), whose mirror twins (MirrorTwins.h) show the
   *  same section; none when the model knows no global shape. */
  virtual std::vector<MirrorPlane> mirrorPlanes() const { return {}; }
};

/** The normals of an ellipsoid model F(P) = (P − c)ᵀ Q (P − c) − 1:
 *  n = ∇F / ‖∇F‖ with ∇F = 2 Q (P − c), evaluated at P itself even when P is off the
 *  model's surface (the model is only an estimate of the organ). */
class EllipsoidNormalModel : public SurfaceNormalModel {
 public:
  explicit EllipsoidNormalModel(const Ellipsoid& model) : model_(model) {}
  /** \copydoc SurfaceNormalModel::normal
   *  Zero only at the centre c, where ∇F vanishes; \p index is unused. */
  Eigen::Vector3d normal(const Eigen::Vector3d& wP, std::size_t index) const override;
  /** Its three principal planes: through c, normal to each of its axes. */
  std::vector<MirrorPlane> mirrorPlanes() const override;
  const Ellipsoid& ellipsoid() const { return model_; }

 private:
  Ellipsoid model_;
};

}  // namespace usvs
