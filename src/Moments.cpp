#include "usvs/Moments.h"

#include <cmath>

namespace usvs {

double signedArea(const std::vector<Eigen::Vector2d>& xy) {
  double twice = 0.0;
  for (std::size_t k = 0; k < xy.size(); ++k) {
    const Eigen::Vector2d& p = xy[k];
    const Eigen::Vector2d& q = xy[(k + 1) % xy.size()];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * twice;
}

Moments Moments::ofPolygon(const std::vector<Eigen::Vector2d>& xy) {
  Moments m;
  const std::size_t n = xy.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double x0 = xy[k].x(), y0 = xy[k].y();
    const double x1 = xy[(k + 1) % n].x(), y1 = xy[(k + 1) % n].y();
    const double c = x0 * y1 - x1 * y0;
    m.m00 += c;
    m.m10 += (x0 + x1) * c;
    m.m01 += (y0 + y1) * c;
    m.m20 += (x0 * x0 + x0 * x1 + x1 * x1) * c;
    m.m02 += (y0 * y0 + y0 * y1 + y1 * y1) * c;
    m.m11 += (x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * c;
  }
  const double sign = m.m00 < 0 ? -1.0 : 1.0;
  m.m00 *= sign / 2;
  m.m10 *= sign / 6;
  m.m01 *= sign / 6;
  m.m20 *= sign / 12;
  m.m02 *= sign / 12;
  m.m11 *= sign / 24;
  return m;
}

Moments Moments::ofCoverage(const FloatImage& coverage) {
  const ImageGeometry& g = coverage.geometry;
  const double s2 = g.pixel_m * g.pixel_m;
  Moments m;
  for (int v = 0; v < coverage.pixels.rows; ++v) {
    const float* row = coverage.pixels.ptr<float>(v);
    const double y = g.y(v);
    for (int u = 0; u < coverage.pixels.cols; ++u) {
      if (row[u] <= 0.f) continue;
      const double w = row[u] * s2, x = g.x(u);
      m.m00 += w;
      m.m10 += w * x;
      m.m01 += w * y;
      m.m20 += w * (x * x + s2 / 12);
      m.m11 += w * x * y;
      m.m02 += w * (y * y + s2 / 12);
    }
  }
  return m;
}

Features Features::of(const Moments& m) {
  Features f;
  f.a = m.m00;
  f.xg = m.m10 / m.m00;
  f.yg = m.m01 / m.m00;
  const double mu20 = m.mu20(), mu11 = m.mu11(), mu02 = m.mu02();
  f.alpha = 0.5 * std::atan2(2 * mu11, mu20 - mu02);
  const double root = std::sqrt((mu20 - mu02) * (mu20 - mu02) + 4 * mu11 * mu11);
  f.l1 = std::sqrt(2 * (mu20 + mu02 + root) / m.m00);
  return f;
}

const std::array<const char*, 5>& Features::names() {
  static const std::array<const char*, 5> n{"xg", "yg", "alpha", "area", "l1"};
  return n;
}

double wrapAlpha(double dalpha) {
  double d = std::fmod(dalpha, M_PI);
  if (d > M_PI / 2) d -= M_PI;
  if (d <= -M_PI / 2) d += M_PI;
  return d;
}

Eigen::Matrix<double, 5, 1> featureError(const Features& s, const Features& s_star) {
  Eigen::Matrix<double, 5, 1> e = s.vector() - s_star.vector();
  e(2) = wrapAlpha(e(2));
  return e;
}

}  // namespace usvs
