/** Tests of the moments and features (Moments.h): polygon moments by Green's theorem
 *  against closed forms and against pixel coverage, order 3 included; the Fourier curve's
 *  closed-form moments against a fine polygon of the curve; the features' conventions
 *  (α of a rotated ellipse, l1 with the outer square root, α wrapping) and the sixth
 *  feature's invariances. */
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "usvs/Ellipsoid.h"
#include "usvs/FourierCurve.h"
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

/** The centred moments of order 3 on the scale s^(5/2) of the region (s = m00). */
void expectThirdOrderNear(const Moments& m, const Moments& ref, double relative) {
  const double scale = std::pow(ref.m00, 2.5);
  for (const auto& [p, q] : {std::pair{3, 0}, {2, 1}, {1, 2}, {0, 3}})
    EXPECT_NEAR(m.mu(p, q), ref.mu(p, q), relative * scale) << "mu" << p << q;
}

/** Centred moments of order 3 below \p relative of a^(5/2): a centrally symmetric region. */
void expectNoThirdOrder(const Moments& m, double relative) {
  const double scale = std::pow(m.m00, 2.5);
  for (const auto& [p, q] : {std::pair{3, 0}, {2, 1}, {1, 2}, {0, 3}})
    EXPECT_NEAR(m.mu(p, q), 0.0, relative * scale) << "mu" << p << q;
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
  const double tol3 = 1e-18;  // m_ij of order 3 are ~1e-10 m⁵ here
  EXPECT_NEAR(m.m30, I(x0, x1, 3) * I(y0, y1, 0), tol3);
  EXPECT_NEAR(m.m21, I(x0, x1, 2) * I(y0, y1, 1), tol3);
  EXPECT_NEAR(m.m12, I(x0, x1, 1) * I(y0, y1, 2), tol3);
  EXPECT_NEAR(m.m03, I(x0, x1, 0) * I(y0, y1, 3), tol3);
  // A rectangle is centrally symmetric: no centred moment of order 3, no skew.
  expectNoThirdOrder(m, 1e-12);
  EXPECT_NEAR(skewInvariant(m), 0.0, 1e-10);
}

TEST(Moments, TranslatedIsTheMomentOfTheMovedPolygon) {
  std::vector<Eigen::Vector2d> xy{{-0.010, 0.025}, {0.008, 0.025},  {0.008, 0.031},
                                  {-0.003, 0.031}, {-0.003, 0.046}, {-0.010, 0.046}};
  const Eigen::Vector2d t(0.004, -0.012);
  const Moments moved = Moments::ofPolygon(xy).translated(t);
  for (Eigen::Vector2d& p : xy) p += t;
  const Moments ref = Moments::ofPolygon(xy);
  for (int i = 0; i <= 3; ++i)
    for (int j = 0; i + j <= 3; ++j)
      EXPECT_NEAR(moved.raw(i, j), ref.raw(i, j), 1e-12 * std::abs(ref.raw(i, j)) + 1e-20) << "m" << i << j;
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
  expectThirdOrderNear(Moments::ofPolygon(polygonOf(e, 2000)), e.moments(), 1e-9);
  expectNoThirdOrder(e.moments(), 1e-12);  // central symmetry: μ_pq = 0 for p + q = 3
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
  // The L is skewed (ς = 0.032): its order-3 moments as well.
  const Moments polygon = Moments::ofPolygon(xy), coverage = Moments::ofCoverage(rasterise(xy, image, 8));
  std::cout << "L-shape: skew " << skewInvariant(polygon) << " (polygon), " << skewInvariant(coverage)
            << " (coverage)\n";
  expectThirdOrderNear(coverage, polygon, 2e-4);
  EXPECT_NEAR(skewInvariant(coverage), skewInvariant(polygon), 2e-3 * skewInvariant(polygon));
}

/** A curve with several harmonics (an egg-like, 3-lobed section), h = 4, N = 64, in pixels. */
FourierCurve lobedCurve() {
  FourierCurve curve(4, 64);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(9);
  q << 40, 3.0, 6.0, 4.0, 0.5, -2.0, 1.0, -1.5, 0.7;
  curve.set({128.0, 140.0}, q);
  return curve;
}

TEST(Moments, FourierCurveClosedFormEqualsAFinePolygonOfTheCurveUpToOrder3) {
  const FourierCurve curve = lobedCurve();
  std::vector<Eigen::Vector2d> fine;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double psi = 2 * M_PI * k / n;
    fine.push_back(curve.centre() + curve.rho(psi) * Eigen::Vector2d(std::cos(psi), std::sin(psi)));
  }
  const Moments closed = curve.momentsPx(), polygon = Moments::ofPolygon(fine);
  // The N-gon lacks ≈ (2π/N)²/6 = 1.6e-8 of the area.
  expectMomentsNear(closed, polygon, 1e-7);
  expectThirdOrderNear(closed, polygon, 1e-7);
  EXPECT_GT(skewInvariant(closed), 1e-3);
  EXPECT_NEAR(skewInvariant(closed), skewInvariant(polygon), 1e-6 * skewInvariant(closed));
  // In the probe plane: the same region through x = (u − u0)·s, y = v·s.
  const ImageGeometry g;
  std::vector<Eigen::Vector2d> fine_m;
  for (const Eigen::Vector2d& p : fine) fine_m.push_back(g.toProbe(p));
  const Moments probe = curve.momentsProbe(g), probe_polygon = Moments::ofPolygon(fine_m);
  expectThirdOrderNear(probe, probe_polygon, 1e-7);
  EXPECT_NEAR(skewInvariant(probe), skewInvariant(closed), 1e-9);  // scale invariant
}

TEST(FourierCurve, CoverageIsTheSameRegionInsideAndAcrossTheImageBorder) {
  // The coverage is drawn over the curve's bounding box only. It must be the window of the
  // same curve's coverage on an image three times as wide, on which the curve lies whole,
  // to the bit, wherever the image's border cuts the curve, but on the image's rim, where
  // OpenCV's scan conversion of the clipped polygon moves a sub-pixel or two; and cover the
  // curve's area.
  const ImageGeometry g;
  ImageGeometry wide = g;
  wide.width = wide.height = 3 * g.width;
  const Eigen::Vector2d shift(g.width, g.height);
  const FourierCurve lobed = lobedCurve();
  const double area = lobed.momentsPx().m00;
  for (const Eigen::Vector2d& centre : {Eigen::Vector2d(128.0, 140.0), Eigen::Vector2d(20.3, 240.6),
                                        Eigen::Vector2d(250.0, 10.0), Eigen::Vector2d(-30.2, 128.0)}) {
    FourierCurve curve = lobed, whole = lobed;
    curve.set(centre, lobed.q());
    whole.set(centre + shift, lobed.q());
    const cv::Mat1f all = whole.coverage(wide).pixels;
    const cv::Mat1f window = all(cv::Rect(g.width, g.height, g.width, g.height));
    const cv::Mat1f cut = curve.coverage(g).pixels;
    const cv::Rect inner(1, 1, g.width - 2, g.height - 2);
    EXPECT_EQ(cv::norm(cut(inner), window(inner), cv::NORM_INF), 0.0) << "centre " << centre.transpose();
    EXPECT_LE(cv::norm(cut, window, cv::NORM_INF), 0.125) << "centre " << centre.transpose();
    EXPECT_NEAR(cv::sum(all)[0] / area, 1.0, 0.01) << "centre " << centre.transpose();
  }
}

TEST(SkewInvariant, IsInvariantToInPlaneMotionsAndScaleAndZeroWhenCentrallySymmetric) {
  const FourierCurve curve = lobedCurve();
  std::vector<Eigen::Vector2d> xy;
  for (int k = 0; k < 4000; ++k) {
    const double psi = 2 * M_PI * k / 4000;
    xy.push_back(curve.rho(psi) * Eigen::Vector2d(std::cos(psi), std::sin(psi)) * 1e-4);  // 0.1 mm px
  }
  const double skew = skewInvariant(Moments::ofPolygon(xy));
  ASSERT_GT(skew, 1e-3);
  for (const double angle : {0.3, 1.7, -2.9}) {
    std::vector<Eigen::Vector2d> moved;
    const Eigen::Rotation2Dd R(angle);
    for (const Eigen::Vector2d& p : xy) moved.push_back(Eigen::Vector2d(0.003, 0.041) + 1.7 * (R * p));
    EXPECT_NEAR(skewInvariant(Moments::ofPolygon(moved)), skew, 1e-10) << "rotation " << angle;
  }
  // ρ = 10 + 2 cos 2θ is centrally symmetric (ρ(θ + π) = ρ(θ)): ς = 0.
  std::vector<Eigen::Vector2d> symmetric;
  for (int k = 0; k < 4000; ++k) {
    const double psi = 2 * M_PI * k / 4000;
    symmetric.push_back((10 + 2 * std::cos(2 * psi)) * Eigen::Vector2d(std::cos(psi), std::sin(psi)));
  }
  EXPECT_NEAR(skewInvariant(Moments::ofPolygon(symmetric)), 0.0, 1e-12);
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
