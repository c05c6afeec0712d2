#include "usvs/MirrorTwins.h"

#include <algorithm>
#include <cmath>

#include "usvs/Pose.h"

namespace usvs {

vpHomogeneousMatrix mirrored(const vpHomogeneousMatrix& wMp, const MirrorPlane& plane) {
  const Eigen::Matrix3d S = Eigen::Matrix3d::Identity() - 2 * plane.normal * plane.normal.transpose();
  const Eigen::Matrix3d wRp = S * toEigen(wMp.getRotationMatrix()) * Eigen::Vector3d(1, 1, -1).asDiagonal();
  const Eigen::Vector3d wtp = S * (toEigen(wMp.getTranslationVector()) - plane.point_m) + plane.point_m;
  return homogeneous(wRp, wtp);
}

std::vector<vpHomogeneousMatrix> mirrorTwins(const vpHomogeneousMatrix& wMp, const std::vector<MirrorPlane>& planes) {
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  std::vector<const MirrorPlane*> across;
  for (const MirrorPlane& p : planes)
    if (std::abs(p.normal.dot(wRp.col(1))) < std::sqrt(0.5)) across.push_back(&p);
  std::stable_sort(across.begin(), across.end(), [&](const MirrorPlane* a, const MirrorPlane* b) {
    return std::abs(a->normal.dot(wRp.col(2))) > std::abs(b->normal.dot(wRp.col(2)));
  });
  std::vector<vpHomogeneousMatrix> twins;
  for (const MirrorPlane* p : across) twins.push_back(mirrored(wMp, *p));
  return twins;
}

}  // namespace usvs
