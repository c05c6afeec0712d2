#include "usvs/SecantUpdate.h"

#include <stdexcept>

#include <visp3/core/vpExponentialMap.h>

#include "usvs/Moments.h"
#include "usvs/Pose.h"

namespace usvs {
namespace {

/** Below this ξᵀ D² ξ [m²] (a window without motion) there is no secant to fit. */
constexpr double kMinMotion2 = 1e-12;

}  // namespace

SecantUpdate::SecantUpdate(double gain, int frames, double ell)
    : gain_(gain), frames_(std::size_t(frames)), dL_(Eigen::MatrixXd::Zero(5, 6)) {
  if (!(gain >= 0 && gain <= 1) || frames < 1 || !(ell > 0))
    throw std::invalid_argument("SecantUpdate: gain in 0..1, frames >= 1 and ell > 0");
  D2_ << 1, 1, 1, ell * ell, ell * ell, ell * ell;
}

void SecantUpdate::reset() {
  window_.clear();
  dL_.setZero();
}

void SecantUpdate::observe(const vpHomogeneousMatrix& wMp, const Eigen::VectorXd& e, const Eigen::MatrixXd& L) {
  if (gain_ <= 0) return;
  window_.push_back({wMp, e.head(5)});
  if (window_.size() <= frames_) return;
  const Sample& first = window_.front();
  const Screw xi = toScrew(vpExponentialMap::inverse(first.wMp.inverse() * wMp, 1.0));
  Eigen::VectorXd de = e.head(5) - first.e;
  de(2) = wrapAlpha(de(2));
  const Screw D2xi = D2_.cwiseProduct(xi);
  const double norm2 = xi.dot(D2xi);
  if (norm2 > kMinMotion2) dL_ += gain_ * (de - (L.topRows(5) + dL_) * xi) * D2xi.transpose() / norm2;
  window_.pop_front();
}

}  // namespace usvs
