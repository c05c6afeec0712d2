#include "usvs/SurfaceNormalModel.h"

#include <Eigen/Eigenvalues>

namespace usvs {

Eigen::Vector3d EllipsoidNormalModel::normal(const Eigen::Vector3d& wP, std::size_t /*index*/) const {
  const Eigen::Vector3d gradient = model_.gradF(wP);
  const double norm = gradient.norm();
  return norm > 0.0 ? Eigen::Vector3d(gradient / norm) : Eigen::Vector3d::Zero();
}

std::vector<MirrorPlane> EllipsoidNormalModel::mirrorPlanes() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(model_.Q());  // Q = R diag(1/a², 1/b², 1/c²) Rᵀ
  std::vector<MirrorPlane> planes;
  for (int i = 0; i < 3; ++i) planes.push_back({model_.center(), axes.eigenvectors().col(i)});
  return planes;
}

}  // namespace usvs
