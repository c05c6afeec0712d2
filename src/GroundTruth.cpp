#include "usvs/GroundTruth.h"

#include <algorithm>

#include "usvs/Pose.h"

namespace usvs {

TrueSection trueSection(const ObjectShape& object, const vpHomogeneousMatrix& wMp, const ImageGeometry& image,
                        int supersample) {
  TrueSection t;
  t.coverage = FloatImage(image);
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d wtp = toEigen(wMp.getTranslationVector());
  auto inside = [&](double u, double v) {
    return object.contains(wtp + wRp.col(0) * image.x(u) + wRp.col(1) * image.y(v));
  };
  // Pixel centres first; pixels whose 3×3 neighbourhood is mixed are supersampled.
  cv::Mat1b centre(image.height, image.width);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) centre(v, u) = inside(u, v) ? 1 : 0;
  const int s = std::max(1, supersample);
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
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
