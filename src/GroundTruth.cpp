#include "usvs/GroundTruth.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "usvs/Pose.h"

namespace usvs {
namespace {

/** The ellipse where the image plane cuts the object's bounding ellipsoid, on the pixel grid
 *  (x ↦ u and y ↦ v keep the angle θ): it holds the section. */
class BoundingEllipse {
 public:
  BoundingEllipse(const Ellipse& e, const ImageGeometry& image)
      : uc_(image.u(e.center.x())), vc_(image.v(e.center.y())), size_(image.width, image.height) {
    // (Δu, Δv) inside iff a Δu² + 2 b Δu Δv + c Δv² ≤ 1, for the semi-axes A, B in pixels.
    const double A = e.A / image.pixel_m, B = e.B / image.pixel_m;
    const double co = std::cos(e.theta), si = std::sin(e.theta);
    a_ = co * co / (A * A) + si * si / (B * B);
    b_ = co * si * (1.0 / (A * A) - 1.0 / (B * B));
    c_ = si * si / (A * A) + co * co / (B * B);
  }

  /** Its bounding rectangle grown by one pixel, clipped to the image: the half-widths are
   *  √((Q⁻¹)_uu) = √(c / (ac − b²)) and √((Q⁻¹)_vv) = √(a / (ac − b²)) px. */
  cv::Rect rect() const {
    const double det = a_ * c_ - b_ * b_, hu = std::sqrt(c_ / det), hv = std::sqrt(a_ / det);
    const cv::Rect r(cv::Point(int(std::floor(uc_ - hu)) - 1, int(std::floor(vc_ - hv)) - 1),
                     cv::Point(int(std::ceil(uc_ + hu)) + 2, int(std::ceil(vc_ + hv)) + 2));
    return r & cv::Rect(cv::Point(0, 0), size_);
  }

  /** The columns [first, last) of row v whose pixel centres may lie in the ellipse (one more
   *  on each side than those that do), within [u0, u1); first ≥ last where there is none. */
  std::pair<int, int> columns(int v, int u0, int u1) const {
    const double dv = v - vc_, disc = b_ * b_ * dv * dv - a_ * (c_ * dv * dv - 1.0);
    if (disc < 0.0) return {u0, u0};
    const double root = std::sqrt(disc) / a_, mid = uc_ - b_ * dv / a_;
    return {std::max(u0, int(std::floor(mid - root)) - 1), std::min(u1, int(std::ceil(mid + root)) + 2)};
  }

 private:
  double uc_, vc_, a_ = 0, b_ = 0, c_ = 0;
  cv::Size size_;
};

/** The coverage of the section on the bounding rectangle of \p bound, whose one-pixel rim lies
 *  outside it: each pixel's centre (evaluated only within \p bound), or the fraction of its
 *  s × s sub-pixel centres where \p inside holds if its 3 × 3 neighbourhood of centres
 *  (replicated at the rim) is mixed. */
template <class Inside>
void coverSection(const BoundingEllipse& bound, int s, const Inside& inside, FloatImage& coverage) {
  const cv::Rect roi = bound.rect();
  if (roi.empty()) return;
  cv::Mat1b centre(roi.height, roi.width, uchar(0));
  for (int v = 0; v < roi.height; ++v) {
    const auto [first, last] = bound.columns(roi.y + v, roi.x, roi.x + roi.width);
    for (int u = first; u < last; ++u) centre(v, u - roi.x) = inside(u, roi.y + v) ? 1 : 0;
  }
  // A pixel is mixed where its 3 × 3 neighbourhood (replicated at the rim) is not uniform.
  cv::Mat1b highest, lowest;
  cv::dilate(centre, highest, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::erode(centre, lowest, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  for (int v = 0; v < roi.height; ++v) {
    for (int u = 0; u < roi.width; ++u) {
      if (highest(v, u) == lowest(v, u)) {
        coverage.pixels(roi.y + v, roi.x + u) = centre(v, u);
        continue;
      }
      const double uc = roi.x + u, vc = roi.y + v;
      int count = 0;
      for (int a = 0; a < s; ++a)
        for (int b = 0; b < s; ++b) count += inside(uc - 0.5 + (b + 0.5) / s, vc - 0.5 + (a + 0.5) / s);
      coverage.pixels(roi.y + v, roi.x + u) = float(count) / float(s * s);
    }
  }
}

}  // namespace

TrueSection trueSection(const ObjectShape& object, const vpHomogeneousMatrix& wMp, const ImageGeometry& image,
                        int supersample) {
  TrueSection t;
  t.coverage = FloatImage(image);
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d wtp = toEigen(wMp.getTranslationVector());
  auto inside = [&](double u, double v) {
    return object.contains(wtp + wRp.col(0) * image.x(u) + wRp.col(1) * image.y(v));
  };
  // Only the pixels where the object can be: the plane's cut of the object's bounding ellipsoid
  // holds the section. Pixel centres first; pixels whose 3×3 neighbourhood is mixed are
  // supersampled.
  if (const std::optional<Ellipse> bound = object.boundingEllipsoid().section(wMp))
    coverSection(BoundingEllipse(*bound, image), std::max(1, supersample), inside, t.coverage);
  if (const Ellipsoid* e = object.ellipsoid()) {
    const auto section = e->section(wMp);
    t.cuts = section.has_value() && cv::sum(t.coverage.pixels)[0] > 0.0;
    if (section) t.moments = section->moments();
  } else {
    t.moments = Moments::ofCoverage(t.coverage);
    t.cuts = t.moments.m00 > 0.0;
  }
  if (t.cuts) t.features = Features::of(t.moments);
  return t;
}

double dice(const FloatImage& a, const FloatImage& b) {
  cv::Mat both;
  cv::min(cv::Mat(a.pixels), cv::Mat(b.pixels), both);
  const double total = cv::sum(a.pixels)[0] + cv::sum(b.pixels)[0];
  return total > 0.0 ? 2.0 * cv::sum(both)[0] / total : 0.0;
}

}  // namespace usvs
