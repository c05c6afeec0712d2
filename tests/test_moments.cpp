/** Tests of the moments and features (Moments.h): polygon moments by Green's theorem
 *  against closed forms and against pixel coverage, and the features' conventions
 *  (α of a rotated ellipse, l1 with the outer square root, α wrapping). */
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "usvs/Ellipsoid.h"
#include "usvs/GroundTruth.h"
#include "usvs/Moments.h"
#include "usvs/ObjectShape.h"

namespace usvs {
namespace {

std::vector<Eigen::Vector2d> polygonOf(const Ellipse& e, int n) {
  std::vector<Eigen::Vector2d> xy;
  for (int k = 0; k < n; ++k) xy.push_back(e.point(2 * M_PI * k / n));
  return xy;
}

/** Coverage of a polygon (x, y) [m] on the image grid, by point-in-polygon tests on a
 *  supersample × supersample grid per pixel. */
FloatImage rasterise(const std::vector<Eigen::Vector2d>& xy, const ImageGeometry& g, int supersample) {
  std::vector<cv::Point2f> uv;
  for (const Eigen::Vector2d& p : xy) uv.emplace_back(float(g.u(p.x())), float(g.v(p.y())));
  const cv::Rect box = cv::boundingRect(uv) & cv::Rect(0, 0, g.width, g.height);
  FloatImage coverage(g);
  for (int v = std::max(0, box.y - 1); v < std::min(g.height, box.br().y + 1); ++v)
    for (int u = std::max(0, box.x - 1); u < std::min(g.width, box.br().x + 1); ++u) {
      int inside = 0;
      for (int a = 0; a < supersample; ++a)
        for (int b = 0; b < supersample; ++b) {
          const cv::Point2f q(float(u - 0.5 + (b + 0.5) / supersample), float(v - 0.5 + (a + 0.5) / supersample));
          inside += cv::pointPolygonTest(uv, q, false) > 0;
        }
      coverage.pixels(v, u) = float(inside) / float(supersample * supersample);
    }
  return coverage;
}

void expectMomentsNear(const Moments& m, const Moments& ref, double relative) {
  // Second moments are compared through the centred ones, on the scale of the largest.
  const double mu = std::max({std::abs(ref.mu20()), std::abs(ref.mu02()), std::abs(ref.mu11())});
  EXPECT_NEAR(m.m00, ref.m00, relative * ref.m00);
  EXPECT_NEAR(m.m10 / m.m00, ref.m10 / ref.m00, relative * std::sqrt(ref.m00));
  EXPECT_NEAR(m.m01 / m.m00, ref.m01 / ref.m00, relative * std::sqrt(ref.m00));
  EXPECT_NEAR(m.mu20(), ref.mu20(), relative * mu);
  EXPECT_NEAR(m.mu11(), ref.mu11(), relative * mu);
  EXPECT_NEAR(m.mu02(), ref.mu02(), relative * mu);
}

TEST(Moments, RectangleHasItsClosedForm) {
  // [x0, x1] × [y0, y1]: m_ij = (x1^{i+1} − x0^{i+1})(y1^{j+1} − y0^{j+1}) / ((i+1)(j+1)).
  const double x0 = -0.004, x1 = 0.006, y0 = 0.030, y1 = 0.037;
  const Moments m = Moments::ofPolygon({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
  auto I = [](double lo, double hi, int k) { return (std::pow(hi, k + 1) - std::pow(lo, k + 1)) / (k + 1); };
  const double tol = 1e-15;
  EXPECT_NEAR(m.m00, I(x0, x1, 0) * I(y0, y1, 0), tol);
  EXPECT_NEAR(m.m10, I(x0, x1, 1) * I(y0, y1, 0), tol);
  EXPECT_NEAR(m.m01, I(x0, x1, 0) * I(y0, y1, 1), tol);
  EXPECT_NEAR(m.m20, I(x0, x1, 2) * I(y0, y1, 0), tol);
  EXPECT_NEAR(m.m11, I(x0, x1, 1) * I(y0, y1, 1), tol);
  EXPECT_NEAR(m.m02, I(x0, x1, 0) * I(y0, y1, 2), tol);
}

TEST(Moments, PolygonOrientationDoesNotMatter) {
  const Ellipse e{{0.002, 0.035}, 0.012, 0.007, 0.4};
  std::vector<Eigen::Vector2d> xy = polygonOf(e, 500);
  const Moments ccw = Moments::ofPolygon(xy);
  std::reverse(xy.begin(), xy.end());
  expectMomentsNear(Moments::ofPolygon(xy), ccw, 1e-12);
}

TEST(Moments, FinePolygonOnAnEllipseHasTheEllipseMoments) {
  const Ellipse e{{-0.003, 0.041}, 0.015, 0.006, -1.1};
  // An inscribed N-gon lacks a fraction ≈ (2π/N)²/6 of the area: 1.6e-6 at N = 2000.
  expectMomentsNear(Moments::ofPolygon(polygonOf(e, 2000)), e.moments(), 1e-5);
}

TEST(Moments, PolygonMatchesCoverageOfTheTrueSection) {
  const Eigen::Matrix3d wRo = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).matrix();
  const EllipsoidShape object({0.0, 0.040, 0.0}, {0.020, 0.012, 0.010}, wRo);
  const ImageGeometry image;  // 256 × 256, 0.2 mm
  const vpHomogeneousMatrix wMp(0.001, 0.004, 0.003, 0.1, -0.15, 0.2);
  const TrueSection truth = trueSection(object, wMp, image, 8);
  ASSERT_TRUE(truth.cuts);
  const auto section = object.ellipsoid()->section(wMp);
  ASSERT_TRUE(section.has_value());
  const Moments polygon = Moments::ofPolygon(polygonOf(*section, 2000));
  const Moments coverage = Moments::ofCoverage(truth.coverage);
  // Boundary pixels are resolved to 1/64 of their area; measured: area 2e-5, centroid
  // 0.001 px, centred second moments 6e-5 relative.
  expectMomentsNear(coverage, polygon, 2e-4);
}

TEST(Moments, NonConvexPolygonMatchesItsRasterisedCoverage) {
  // An L-shaped hexagon, rotated by 0.3 rad about (0, 0.035).
  std::vector<Eigen::Vector2d> xy{{-0.010, 0.025}, {0.008, 0.025},  {0.008, 0.031},
                                  {-0.003, 0.031}, {-0.003, 0.046}, {-0.010, 0.046}};
  const Eigen::Rotation2Dd R(0.3);
  for (Eigen::Vector2d& p : xy) p = Eigen::Vector2d(0.0, 0.035) + R * (p - Eigen::Vector2d(0.0, 0.035));
  const ImageGeometry image;
  // Measured: area 6e-6, centred second moments 3e-5 relative.
  expectMomentsNear(Moments::ofCoverage(rasterise(xy, image, 8)), Moments::ofPolygon(xy), 2e-4);
}

TEST(Features, RotatedEllipseHasItsAngleAxisAndArea) {
  for (double degrees : {30.0, -60.0, 89.0, 0.0, 45.0}) {
    const double theta = degrees * M_PI / 180;
    const Ellipse e{{0.001, 0.038}, 0.014, 0.008, theta};
    for (const Moments& m : {e.moments(), Moments::ofPolygon(polygonOf(e, 4000))}) {
      const Features f = Features::of(m);
      EXPECT_NEAR(f.alpha, theta, 1e-9) << degrees << "°";
      EXPECT_NEAR(f.l1, e.A, 1e-6 * e.A);
      EXPECT_NEAR(f.a, M_PI * e.A * e.B, 1e-5 * f.a);
      EXPECT_NEAR(f.xg, e.center.x(), 1e-12);
      EXPECT_NEAR(f.yg, e.center.y(), 1e-12);
    }
  }
}

TEST(Features, AlphaErrorWrapsModuloPi) {
  EXPECT_NEAR(wrapAlpha(3.0), 3.0 - M_PI, 1e-15);
  EXPECT_NEAR(wrapAlpha(-3.0), M_PI - 3.0, 1e-15);
  EXPECT_NEAR(wrapAlpha(M_PI / 2), M_PI / 2, 1e-15);
  EXPECT_NEAR(wrapAlpha(-M_PI / 2), M_PI / 2, 1e-15);
  EXPECT_NEAR(wrapAlpha(0.2 + 4 * M_PI), 0.2, 1e-14);
  Features s, s_star;
  s.alpha = 1.5;
  s_star.alpha = -1.5;
  s.a = 2e-4;
  s_star.a = 1e-4;
  const Eigen::Matrix<double, 5, 1> e = featureError(s, s_star);
  EXPECT_NEAR(e(2), 3.0 - M_PI, 1e-15);
  EXPECT_NEAR(e(3), 1e-4, 1e-18);
}

}  // namespace
}  // namespace usvs
