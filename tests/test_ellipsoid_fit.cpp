/** Tests of the ellipsoid refined online (EllipsoidFit.h, RefinedEllipsoidModel.h): (R2)'s
 *  distance in closed form, the prior without points, the fit of exact sections from a wrong
 *  prior (seeded poses, printed on failure), which frames join the points, and the model's
 *  normals and planes of symmetry after a sweep through the object. */
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "usvs/EllipsoidFit.h"
#include "usvs/Pose.h"
#include "usvs/RefinedEllipsoidModel.h"

namespace usvs {
namespace {

constexpr double kDeg = M_PI / 180;

/** The egg scene's scale: semi-axes (20, 12, 10) mm at (1, 40, −0.5) mm, turned 5° about (1, 2, 0). */
EllipsoidParameters truth() {
  return {Eigen::Vector3d(1e-3, 40e-3, -0.5e-3), Eigen::Vector3d(20e-3, 12e-3, 10e-3),
          Eigen::AngleAxisd(5 * kDeg, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix()};
}

/** The truth off as the campaigns' wrong models are: 2 mm, 15 %, 8°. */
EllipsoidParameters wrongPrior() {
  EllipsoidParameters p = truth();
  p.center_m += Eigen::Vector3d(2e-3, -1e-3, 1e-3);
  p.semi_axes_m = p.semi_axes_m.cwiseProduct(Eigen::Vector3d(1.15, 0.9, 1.1));
  p.wRo = p.wRo * Eigen::AngleAxisd(8 * kDeg, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  return p;
}

/** A probe above the object looking down (depth y), at elevation z, turned about its own axes. */
vpHomogeneousMatrix probeAt(double x, double z, const Eigen::Vector3d& turn) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(turn.norm(), turn.norm() > 0 ? turn.normalized() : Eigen::Vector3d::UnitX()).toRotationMatrix();
  return homogeneous(R, Eigen::Vector3d(x, 10e-3, z));
}

/** 64 points of the exact section at \p wMp, probe plane [m]; empty where the plane misses. */
std::vector<Eigen::Vector2d> section(const EllipsoidParameters& e, const vpHomogeneousMatrix& wMp) {
  std::vector<Eigen::Vector2d> xy;
  if (const auto s = e.ellipsoid().section(wMp))
    for (int k = 0; k < 64; ++k) xy.push_back(s->point(2 * M_PI * k / 64));
  return xy;
}

Eigen::Vector3d world(const vpHomogeneousMatrix& wMp, const Eigen::Vector2d& xy) {
  return transformPoint(wMp, Eigen::Vector3d(xy.x(), xy.y(), 0));
}

double angleBetweenAxes(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(EllipsoidFit, DistanceIsAlongTheRayFromTheCentreExactOnASphere) {
  const EllipsoidParameters sphere{Eigen::Vector3d(0, 0.04, 0), Eigen::Vector3d::Constant(0.01),
                                   Eigen::Matrix3d::Identity()};
  for (const double r : {0.004, 0.01, 0.013})
    EXPECT_NEAR(EllipsoidFit::distance(sphere.center_m, sphere.ellipsoid().Q(),
                                       sphere.center_m + r * Eigen::Vector3d(1, 2, -2) / 3),
                r - 0.01, 1e-15);
  const EllipsoidParameters e = truth();
  for (int k = 0; k < 8; ++k) {  // on the surface, along its own axes' directions
    const Eigen::Vector3d u =
        Eigen::Vector3d(std::cos(k), std::sin(k) * std::cos(2 * k), std::sin(k) * std::sin(2 * k));
    const Eigen::Vector3d P = e.center_m + e.wRo * e.semi_axes_m.cwiseProduct(u);
    EXPECT_NEAR(EllipsoidFit::distance(e.center_m, e.ellipsoid().Q(), P), 0.0, 1e-15) << "k " << k;
  }
}

TEST(EllipsoidFit, WithoutPointsIsThePrior) {
  const EllipsoidFit fit(wrongPrior(), RefinedModelConfig());
  const EllipsoidParameters e = fit.fit({}, truth());
  EXPECT_LE((e.center_m - wrongPrior().center_m).norm(), 1e-9);
  EXPECT_LE((e.semi_axes_m - wrongPrior().semi_axes_m).norm(), 1e-9);
  EXPECT_LE(angleBetweenAxes(e.wRo, wrongPrior().wRo), 1e-6);
}

TEST(EllipsoidFit, RecoversTheEllipsoidFromExactSectionsFromAWrongPrior) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> elevation(-6e-3, 6e-3), lateral(-3e-3, 3e-3), turn(-15 * kDeg, 15 * kDeg);
  std::vector<Eigen::Vector3d> points;
  std::ostringstream poses;
  for (int f = 0; f < 12; ++f) {
    const vpHomogeneousMatrix wMp = probeAt(lateral(rng), elevation(rng), {turn(rng), turn(rng), turn(rng)});
    poses << vpPoseVector(wMp).t() << "\n";
    for (const Eigen::Vector2d& xy : section(truth(), wMp)) points.push_back(world(wMp, xy));
  }
  ASSERT_GE(points.size(), 64u * 10) << poses.str();
  const EllipsoidFit fit(wrongPrior(), RefinedModelConfig());
  const EllipsoidParameters e = fit.fit(points, wrongPrior());
  double worst = 0;
  for (const Eigen::Vector3d& P : points)
    worst = std::max(worst, std::abs(EllipsoidFit::distance(e.center_m, e.ellipsoid().Q(), P)));
  EXPECT_LE(worst, 0.05e-3) << "poses (t, θu):\n" << poses.str();
  EXPECT_LE((e.center_m - truth().center_m).norm(), 0.1e-3) << poses.str();
  EXPECT_LE((e.semi_axes_m.cwiseQuotient(truth().semi_axes_m).array() - 1).abs().maxCoeff(), 0.01)
      << e.semi_axes_m.transpose() << "\n"
      << poses.str();
  EXPECT_LE(angleBetweenAxes(e.wRo, truth().wRo), 0.5 * kDeg) << poses.str();
}

TEST(RefinedEllipsoidModel, TakesAFrameOnlyOnceItMovedOutOfItsPlane) {
  RefinedModelConfig config;
  RefinedEllipsoidModel model(wrongPrior(), config);
  const vpHomogeneousMatrix wMp = probeAt(0, 0, {0.1, 0, 0});
  const std::vector<Eigen::Vector2d> xy = section(truth(), wMp);
  model.update(xy, wMp);
  EXPECT_EQ(model.pointCount(), std::size_t(config.points_per_frame));
  model.update(xy, wMp);                                                                         // the same plane
  model.update(section(truth(), probeAt(4e-3, 0, {0.1, 0, 0})), probeAt(4e-3, 0, {0.1, 0, 0}));  // in it
  EXPECT_EQ(model.pointCount(), std::size_t(config.points_per_frame));
  vpHomogeneousMatrix out = wMp * vpHomogeneousMatrix(0, 0, 0.6e-3, 0, 0, 0);  // 0.6 mm in elevation
  model.update(section(truth(), out), out);
  EXPECT_EQ(model.pointCount(), 2 * std::size_t(config.points_per_frame));
  model.update({}, probeAt(0, 5e-3, {0, 0, 0}));  // no contour: nothing to take
  EXPECT_EQ(model.pointCount(), 2 * std::size_t(config.points_per_frame));
}

TEST(RefinedEllipsoidModel, AfterASweepItsNormalsAndPlanesAreTheObjects) {
  RefinedEllipsoidModel model(wrongPrior(), RefinedModelConfig());
  const Ellipsoid object = truth().ellipsoid();
  const EllipsoidNormalModel exact(object);
  for (int k = 0; k <= 200; ++k) {  // 16 mm in elevation while turning about the depth axis
    const double z = -8e-3 + 16e-3 * k / 200;
    const vpHomogeneousMatrix wMp = probeAt(0, z, {0.1, 0.3 * std::sin(k / 20.0), 0});
    model.update(section(truth(), wMp), wMp);
  }
  ASSERT_GT(model.pointCount(), 300u);
  const EllipsoidParameters& e = model.estimate();
  EXPECT_LE((e.center_m - truth().center_m).norm(), 0.2e-3);
  EXPECT_LE((e.semi_axes_m.cwiseQuotient(truth().semi_axes_m).array() - 1).abs().maxCoeff(), 0.02);
  // The principal planes: each of the model's normals along one of the object's axes.
  for (const MirrorPlane& plane : model.mirrorPlanes()) {
    double best = 0;
    for (int i = 0; i < 3; ++i) best = std::max(best, std::abs(plane.normal.dot(truth().wRo.col(i))));
    EXPECT_GE(best, std::cos(2 * kDeg)) << plane.normal.transpose();
  }
  const vpHomogeneousMatrix wMp = probeAt(1e-3, 2e-3, {0.05, 0.2, 0});
  for (const Eigen::Vector2d& xy : section(truth(), wMp)) {
    const Eigen::Vector3d P = world(wMp, xy);
    EXPECT_GE(std::abs(model.normal(P, 0).dot(exact.normal(P, 0))), std::cos(3 * kDeg)) << P.transpose();
  }
}

}  // namespace
}  // namespace usvs
