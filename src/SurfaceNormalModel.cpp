#include "usvs/SurfaceNormalModel.h"

namespace usvs {

Eigen::Vector3d EllipsoidNormalModel::normal(const Eigen::Vector3d& wP, std::size_t /*index*/) const {
  const Eigen::Vector3d gradient = model_.gradF(wP);
  const double norm = gradient.norm();
  return norm > 0.0 ? Eigen::Vector3d(gradient / norm) : Eigen::Vector3d::Zero();
}

}  // namespace usvs
