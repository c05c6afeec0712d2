#include "usvs/GroundTruth.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "usvs/Pose.h"

namespace usvs {
namespace {

/** Pixels that may hold the section: the bounding rectangle of the polygon where the image
 *  plane cuts the object's box (the points where the box's 12 edges cross the plane z = 0 of
 *  the probe frame), grown by one pixel, clipped to the image; empty if the plane misses it. */
cv::Rect sectionBounds(const ObjectShape& object, const Eigen::Matrix3d& wRp, const Eigen::Vector3d& wtp,
                       const ImageGeometry& image) {
  const Eigen::AlignedBox3d box = object.bounds();
  Eigen::Vector3d pC[8];  // the corners in the probe frame [m]
  for (int c = 0; c < 8; ++c) pC[c] = wRp.transpose() * (box.corner(Eigen::AlignedBox3d::CornerType(c)) - wtp);
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  auto cover = [&](const Eigen::Vector3d& pP) {
    u0 = std::min(u0, image.u(pP.x()));
    u1 = std::max(u1, image.u(pP.x()));
    v0 = std::min(v0, image.v(pP.y()));
    v1 = std::max(v1, image.v(pP.y()));
  };
  for (int a = 0; a < 8; ++a) {
    if (pC[a].z() == 0.0) cover(pC[a]);
    for (int bit = 1; bit < 8; bit <<= 1) {  // the edges from corner a to the corners one bit above it
      if (a & bit) continue;
      const Eigen::Vector3d& pA = pC[a];
      const Eigen::Vector3d& pB = pC[a | bit];
      if ((pA.z() < 0.0 && pB.z() > 0.0) || (pA.z() > 0.0 && pB.z() < 0.0))
        cover(pA + (pB - pA) * (pA.z() / (pA.z() - pB.z())));
    }
  }
  if (u0 > u1) return {};
  const cv::Rect all(0, 0, image.width, image.height);
  const cv::Rect r(cv::Point(int(std::floor(u0)) - 1, int(std::floor(v0)) - 1),
                   cv::Point(int(std::ceil(u1)) + 2, int(std::ceil(v1)) + 2));
  return r & all;
}

/** The coverage of the section on the rectangle \p roi, whose one-pixel rim lies outside it:
 *  each pixel's centre, or the fraction of its s × s sub-pixel centres where \p inside holds
 *  if its 3 × 3 neighbourhood of centres (replicated at the rim) is mixed. */
template <class Inside>
void coverSection(const cv::Rect& roi, int s, const Inside& inside, FloatImage& coverage) {
  cv::Mat1b centre(roi.height, roi.width, uchar(0));
  for (int v = 0; v < roi.height; ++v)
    for (int u = 0; u < roi.width; ++u) centre(v, u) = inside(roi.x + u, roi.y + v) ? 1 : 0;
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
  // Only the pixels where the object can be: the plane's cut of the object's box contains the
  // section. Pixel centres first; pixels whose 3×3 neighbourhood is mixed are supersampled.
  const cv::Rect roi = sectionBounds(object, wRp, wtp, image);
  if (!roi.empty()) coverSection(roi, std::max(1, supersample), inside, t.coverage);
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
