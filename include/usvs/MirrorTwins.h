#pragma once
/** \file MirrorTwins.h
 *  The twins of a probe pose that an object's planes of symmetry make (docs/sixth_feature.md,
 *  "Mirror twins").
 *
 *  If the object is symmetric about the plane Π (point p, unit normal n), S = I − 2 n nᵀ, then
 *  the probe pose
 *
 *      wRp' = S wRp diag(1, 1, −1),   wtp' = S (wtp − p) + p                                (M1)
 *
 *  sees the same section at the same place in its image as wMp: S maps the object onto itself
 *  and the image plane of wMp onto that of wMp', and diag(1, 1, −1) turns the elevation axis
 *  back, so that wRp' is a rotation, without moving the image's x and y. No feature of the
 *  section tells the two apart; the speckle does. */
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

namespace usvs {

/** A plane of symmetry in the world frame. */
struct MirrorPlane {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  ///< a point of the plane [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit normal
};

/** (M1): the pose that sees in \p plane's mirror what \p wMp sees. */
vpHomogeneousMatrix mirrored(const vpHomogeneousMatrix& wMp, const MirrorPlane& plane);

/** The mirror twins (M1) of \p wMp that a probe on the same side of the object can reach: those
 *  of the planes whose normal makes more than 45° with the probe's depth axis y (a plane across
 *  the depth would put the probe beyond the object), the plane nearest to perpendicular to the
 *  elevation axis z first. */
std::vector<vpHomogeneousMatrix> mirrorTwins(const vpHomogeneousMatrix& wMp, const std::vector<MirrorPlane>& planes);

}  // namespace usvs
