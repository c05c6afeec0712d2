// Ground-truth sections: dense sampling against the ellipse closed form.
#include <gtest/gtest.h>

#include <random>

#include "usvs/GroundTruth.h"

using namespace usvs;

namespace {

ObjectConfig ellipsoidConfig() {
  ObjectConfig c;
  c.shape = ShapeKind::ellipsoid;
  c.center_m = {1e-3, 30e-3, 2e-3};
  c.semi_axes_m = {14e-3, 9e-3, 7e-3};
  c.rotation_rad = {0.2, -0.3, 0.5};
  return c;
}

}  // namespace

TEST(GroundTruth, SampledSectionMatchesEllipseClosedForm) {
  const auto object = makeObject(ellipsoidConfig());
  ASSERT_NE(object->ellipsoid(), nullptr);
  const ImageGeometry image;  // 256², 0.2 mm
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(-1, 1);
  int tested = 0;
  for (int n = 0; n < 40 && tested < 15; ++n) {
    const Pose pose{Eigen::Vector3d(U(rng) * 3e-3, 2e-3 + U(rng) * 2e-3, 2e-3 + U(rng) * 4e-3),
                    Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.3};
    const TrueSection t = trueSection(*object, pose.matrix(), image);
    if (!t.cuts || t.moments.m00 < 20e-6) continue;
    ++tested;
    const Moments sampled = Moments::ofCoverage(t.coverage);
    const Features fs = Features::of(sampled), fe = Features::of(t.moments);
    const double px = image.pixel_m;
    EXPECT_NEAR(sampled.m00 / t.moments.m00, 1.0, 5e-3)
        << "pose " << pose.t_m.transpose() << " | " << pose.thetau_rad.transpose();
    EXPECT_NEAR(fs.xg, fe.xg, 0.05 * px);
    EXPECT_NEAR(fs.yg, fe.yg, 0.05 * px);
    EXPECT_NEAR(fs.l1, fe.l1, 0.1 * px);
    EXPECT_NEAR(wrapAlpha(fs.alpha - fe.alpha), 0.0, 0.01);
  }
  EXPECT_GE(tested, 15);
}

TEST(GroundTruth, EllipsoidSectionThroughTheCentreHasTheAxes) {
  ObjectConfig c = ellipsoidConfig();
  c.rotation_rad.setZero();
  c.center_m = {0, 30e-3, 0};
  const auto object = makeObject(c);
  const auto e = object->ellipsoid()->section(vpHomogeneousMatrix());  // the plane z = 0
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->A, 14e-3, 1e-12);
  EXPECT_NEAR(e->B, 9e-3, 1e-12);
  EXPECT_NEAR(e->center.y(), 30e-3, 1e-12);
  const Features f = Features::of(e->moments());
  EXPECT_NEAR(f.l1, 14e-3, 1e-12);
  EXPECT_NEAR(f.a, M_PI * 14e-3 * 9e-3, 1e-15);
}

TEST(GroundTruth, PlaneMissingTheObjectCutsNothing) {
  const auto object = makeObject(ellipsoidConfig());
  const TrueSection t = trueSection(*object, vpHomogeneousMatrix(0, 0, 30e-3, 0, 0, 0), ImageGeometry());
  EXPECT_FALSE(t.cuts);
}

TEST(GroundTruth, EggAndLobedSectionsAreSampledConsistently) {
  for (const ShapeKind shape : {ShapeKind::egg, ShapeKind::lobed}) {
    ObjectConfig c;
    c.shape = shape;
    const auto object = makeObject(c);
    const vpHomogeneousMatrix wMp(0, 5e-3, 2e-3, 0.05, -0.05, 0);
    const TrueSection coarse = trueSection(*object, wMp, ImageGeometry(), 2);
    const TrueSection fine = trueSection(*object, wMp, ImageGeometry(), 8);
    ASSERT_TRUE(fine.cuts) << toString(shape);
    EXPECT_NEAR(coarse.moments.m00 / fine.moments.m00, 1.0, 5e-3) << toString(shape);
    EXPECT_GT(dice(coarse.coverage, fine.coverage), 0.995) << toString(shape);
  }
}

TEST(GroundTruth, LobedObjectIsClearlyNotAnEllipse) {
  // Its central section deviates from the equivalent ellipse by far more than an egg's.
  auto ellipseMismatch = [](ShapeKind shape) {
    ObjectConfig c;
    c.shape = shape;
    c.semi_axes_m = {15e-3, 15e-3, 10e-3};
    const auto object = makeObject(c);
    const vpHomogeneousMatrix wMp(0, 5e-3, 0, 0, 0, 0);
    const TrueSection t = trueSection(*object, wMp, ImageGeometry());
    const Features f = Features::of(t.moments);
    // The equivalent ellipse of the same moments, drawn as a coverage image.
    const double mu20 = t.moments.mu20(), mu02 = t.moments.mu02(), mu11 = t.moments.mu11();
    const double root = std::sqrt((mu20 - mu02) * (mu20 - mu02) + 4 * mu11 * mu11);
    const double l2 = std::sqrt(2 * (mu20 + mu02 - root) / f.a);
    FloatImage e(t.coverage.geometry);
    const ImageGeometry& g = e.geometry;
    for (int v = 0; v < g.height; ++v)
      for (int u = 0; u < g.width; ++u) {
        const double dx = g.x(u) - f.xg, dy = g.y(v) - f.yg;
        const double a = std::cos(f.alpha) * dx + std::sin(f.alpha) * dy;
        const double b = -std::sin(f.alpha) * dx + std::cos(f.alpha) * dy;
        e.pixels(v, u) = (a * a / (f.l1 * f.l1) + b * b / (l2 * l2)) <= 1.0 ? 1.f : 0.f;
      }
    return 1.0 - dice(t.coverage, e);
  };
  const double lobed = ellipseMismatch(ShapeKind::lobed), egg = ellipseMismatch(ShapeKind::egg);
  EXPECT_GT(lobed, 0.08) << "egg " << egg;
  EXPECT_GT(lobed, 2.5 * egg) << "egg " << egg << ", lobed " << lobed;
}
