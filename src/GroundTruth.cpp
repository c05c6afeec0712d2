#include "usvs/GroundTruth.h"

#include <algorithm>
#include <cmath>

#include "usvs/Pose.h"

namespace usvs {
namespace {

/** Pixels that may hold the section: the bounding rectangle of the object's box corners
 *  projected orthogonally onto the image plane, grown by one pixel, clipped to the image. */
cv::Rect sectionBounds(const ObjectShape& object, const Eigen::Matrix3d& wRp, const Eigen::Vector3d& wtp,
                       const ImageGeometry& image) {
  const Eigen::AlignedBox3d box = object.bounds();
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d pP = wRp.transpose() * (box.corner(Eigen::AlignedBox3d::CornerType(c)) - wtp);
    u0 = std::min(u0, image.u(pP.x()));
    u1 = std::max(u1, image.u(pP.x()));
    v0 = std::min(v0, image.v(pP.y()));
    v1 = std::max(v1, image.v(pP.y()));
  }
  const cv::Rect all(0, 0, image.width, image.height);
  const cv::Rect r(cv::Point(int(std::floor(u0)) - 1, int(std::floor(v0)) - 1),
                   cv::Point(int(std::ceil(u1)) + 2, int(std::ceil(v1)) + 2));
  return r & all;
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
  // Only the pixels where the object can be: the object's box projected onto the plane
  // contains the section. Pixel centres first; pixels whose 3×3 neighbourhood is mixed are
  // supersampled.
  const cv::Rect roi = sectionBounds(object, wRp, wtp, image);
  cv::Mat1b centre(image.height, image.width, uchar(0));
  for (int v = roi.y; v < roi.y + roi.height; ++v)
    for (int u = roi.x; u < roi.x + roi.width; ++u) centre(v, u) = inside(u, v) ? 1 : 0;
  const int s = std::max(1, supersample);
  for (int v = roi.y; v < roi.y + roi.height; ++v) {
    for (int u = roi.x; u < roi.x + roi.width; ++u) {
      bool mixed = false;
      for (int dv = -1; dv <= 1 && !mixed; ++dv)
        for (int du = -1; du <= 1 && !mixed; ++du) {
          const int vv = std::clamp(v + dv, 0, image.height - 1), uu = std::clamp(u + du, 0, image.width - 1);
          mixed = centre(vv, uu) != centre(v, u);
        }
      if (!mixed) {
        t.coverage.pixels(v, u) = centre(v, u);
        continue;
      }
      int count = 0;
      for (int a = 0; a < s; ++a)
        for (int b = 0; b < s; ++b) count += inside(u - 0.5 + (b + 0.5) / s, v - 0.5 + (a + 0.5) / s);
      t.coverage.pixels(v, u) = float(count) / float(s * s);
    }
  }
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
