// Ground-truth sections: dense sampling against the ellipse closed form.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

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

TEST(GroundTruth, BoundingEllipsoidHoldsEveryShape) {
  // Seeded random points of a box around each object: every one inside the object lies inside
  // its bounding ellipsoid, and some lie near its surface (the bound is not loose; the egg's
  // scales its three axes by 1 + |k|, where only two need it).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const auto& [shape, k, lobes, amplitude] : {std::tuple{ShapeKind::ellipsoid, 0.0, 3, 0.0},
                                                   {ShapeKind::egg, 0.3, 3, 0.0},
                                                   {ShapeKind::egg, -0.45, 3, 0.0},
                                                   {ShapeKind::lobed, 0.0, 3, 0.25},
                                                   {ShapeKind::lobed, 0.0, 4, 0.6}}) {
    ObjectConfig c = ellipsoidConfig();
    c.shape = shape;
    c.egg_k = k;
    c.lobes = lobes;
    c.lobe_amplitude = amplitude;
    const auto object = makeObject(c);
    const Ellipsoid bound = object->boundingEllipsoid();
    const Eigen::AlignedBox3d box = object->bounds();
    double highest = -1.0;  // the largest F of the bound at a point of the object
    for (int n = 0; n < 200000; ++n) {
      const Eigen::Vector3d wP = box.center() + 0.6 * box.sizes().cwiseProduct(Eigen::Vector3d(U(rng), U(rng), U(rng)));
      if (!object->contains(wP)) continue;
      ASSERT_LE(bound.F(wP), 1e-12) << toString(shape) << " k " << k << " lobes " << lobes << " amplitude " << amplitude
                                    << ": point " << wP.transpose() << " outside the bound";
      highest = std::max(highest, bound.F(wP));
    }
    EXPECT_GT(highest, -0.4) << toString(shape) << " k " << k << " lobes " << lobes << " amplitude " << amplitude;
  }
}

TEST(GroundTruth, CoverageIsEveryPixelSupersampledWhereTheSectionIsCut) {
  // Sections inside the image and cut by its border: the coverage, computed on the pixels
  // the bound leaves, equals each pixel of the whole image supersampled, to within the
  // pixels whose 3 × 3 centres miss a thin sliver of the section.
  const ImageGeometry image;
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const ShapeKind shape : {ShapeKind::ellipsoid, ShapeKind::egg, ShapeKind::lobed}) {
    ObjectConfig c = ellipsoidConfig();
    c.shape = shape;
    const auto object = makeObject(c);
    for (int n = 0; n < 6; ++n) {
      const Pose pose{Eigen::Vector3d(U(rng) * 25e-3, 2e-3 + U(rng) * 25e-3, U(rng) * 5e-3),
                      Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.4};
      const vpHomogeneousMatrix wMp = pose.matrix();
      const TrueSection t = trueSection(*object, wMp, image, 4);
      const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
      const Eigen::Vector3d wtp = toEigen(wMp.getTranslationVector());
      int differing = 0, covered = 0;
      double largest = 0.0;
      for (int v = 0; v < image.height; ++v)
        for (int u = 0; u < image.width; ++u) {
          int count = 0;
          for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) {
              const double x = image.x(u - 0.5 + (b + 0.5) / 4), y = image.y(v - 0.5 + (a + 0.5) / 4);
              count += object->contains(wtp + wRp.col(0) * x + wRp.col(1) * y);
            }
          const double d = std::abs(t.coverage.pixels(v, u) - count / 16.0);
          covered += count > 0;
          differing += d > 0.0;
          largest = std::max(largest, d);
        }
      EXPECT_LE(differing, 2) << toString(shape) << " pose " << pose.t_m.transpose() << " | "
                              << pose.thetau_rad.transpose() << ": " << covered << " pixels covered";
      EXPECT_LE(largest, 0.25) << toString(shape) << " pose " << pose.t_m.transpose();
    }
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
