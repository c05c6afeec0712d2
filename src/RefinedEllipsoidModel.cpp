#include "usvs/RefinedEllipsoidModel.h"

#include <algorithm>
#include <cmath>

#include "usvs/Pose.h"

namespace usvs {

RefinedEllipsoidModel::RefinedEllipsoidModel(const EllipsoidParameters& prior, const RefinedModelConfig& config)
    : fit_(prior, config), config_(config), estimate_(prior), current_(prior.ellipsoid()) {}

Eigen::Vector3d RefinedEllipsoidModel::normal(const Eigen::Vector3d& wP, std::size_t index) const {
  return current_.normal(wP, index);
}

void RefinedEllipsoidModel::update(const std::vector<Eigen::Vector2d>& contour_xy, const vpHomogeneousMatrix& wMp) {
  if (contour_xy.empty()) return;
  auto world = [&](const Eigen::Vector2d& xy) { return transformPoint(wMp, Eigen::Vector3d(xy.x(), xy.y(), 0)); };
  if (last_) {
    // RMS distance of the contour's points to the plane z = 0 of the last frame that joined.
    const Eigen::Vector3d n = toEigen(last_->getRotationMatrix()).col(2), o = toEigen(last_->getTranslationVector());
    double sum = 0;
    for (const Eigen::Vector2d& xy : contour_xy) sum += std::pow(n.dot(world(xy) - o), 2);
    if (std::sqrt(sum / double(contour_xy.size())) < config_.frame_spacing_m) return;
  }
  last_ = wMp;
  const std::size_t stride = std::max<std::size_t>(1, contour_xy.size() / std::size_t(config_.points_per_frame));
  for (std::size_t i = 0; i < contour_xy.size(); i += stride) points_.push_back(world(contour_xy[i]));
  if (points_.size() - fitted_ < std::max<std::size_t>(std::size_t(config_.points_per_frame), fitted_ / 10)) return;
  estimate_ = fit_.fit(points_, estimate_);
  current_ = EllipsoidNormalModel(estimate_.ellipsoid());
  fitted_ = points_.size();
}

}  // namespace usvs
