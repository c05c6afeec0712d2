#pragma once
/** \file RefinedEllipsoidModel.h
 *  model.kind refined: the normals of the ellipsoid model refitted online (EllipsoidFit.h, (R1))
 *  to the contours the loop segments, lifted to the world frame by the probe poses. */
#include <cstddef>
#include <optional>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

#include "usvs/EllipsoidFit.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {

/** The ellipsoid of model.center_mm, semi_axes_mm and rotation_deg as (R1)'s prior, refitted as
 *  the probe sees more of the surface:
 *  - a frame's contour joins the points when the RMS distance of its points to the plane of the
 *    last frame that joined reaches model.refined.frame_spacing_mm (elevation: in-plane motion
 *    shows the same section again), every N / points_per_frame-th of its N points;
 *  - the fit runs again when the points have grown by a tenth since the last fit (at least one
 *    frame's), so that its cost stays proportional to the points. */
class RefinedEllipsoidModel : public SurfaceNormalModel {
 public:
  RefinedEllipsoidModel(const EllipsoidParameters& prior, const RefinedModelConfig& config);

  /** The current estimate's normal, as EllipsoidNormalModel's. */
  Eigen::Vector3d normal(const Eigen::Vector3d& wP, std::size_t index) const override;
  void update(const std::vector<Eigen::Vector2d>& contour_xy, const vpHomogeneousMatrix& wMp) override;
  /** Keeps the points: they are the surface's, whatever the contour does next. */
  void reset() override {}
  /** The current estimate's principal planes. */
  std::vector<MirrorPlane> mirrorPlanes() const override { return current_.mirrorPlanes(); }

  const EllipsoidParameters& estimate() const { return estimate_; }
  std::size_t pointCount() const { return points_.size(); }

 private:
  EllipsoidFit fit_;
  RefinedModelConfig config_;
  EllipsoidParameters estimate_;
  EllipsoidNormalModel current_;
  std::vector<Eigen::Vector3d> points_;
  std::size_t fitted_ = 0;                   ///< points at the last fit
  std::optional<vpHomogeneousMatrix> last_;  ///< the last frame that joined
};

}  // namespace usvs
