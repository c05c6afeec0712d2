/** Tests of the mirror twins (MirrorTwins.h, M1): the twin of a pose in a plane of symmetry of
 *  the object sees the same section, and the twins a probe can reach come in their order; the
 *  plane search goes to them when a sweep finds no peak (PlaneSearch.h, S3). */
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>

#include "scenes.h"
#include "usvs/GroundTruth.h"
#include "usvs/MirrorTwins.h"
#include "usvs/ObjectShape.h"
#include "usvs/PlaneSearch.h"
#include "usvs/Pose.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {
namespace {

constexpr double kDeg = M_PI / 180;

/** The probe.desired of config/egg_simulation.yaml: (0, 12, 3) mm, θu (3°, −15°, 0). */
vpHomogeneousMatrix eggDesired() { return vpHomogeneousMatrix(0.0, 0.012, 0.003, 3 * kDeg, -15 * kDeg, 0.0); }

/** A pose within ±4 mm and ±12° (θu components) of \p wMp. */
vpHomogeneousMatrix near(const vpHomogeneousMatrix& wMp, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return wMp * vpHomogeneousMatrix(0.004 * u(rng), 0.004 * u(rng), 0.004 * u(rng), 12 * kDeg * u(rng),
                                   12 * kDeg * u(rng), 12 * kDeg * u(rng));
}

TEST(MirrorTwins, AMirrorTwinIsAProbePoseAndItsTwinIsThePoseItself) {
  const MirrorPlane plane{{0.001, 0.04, -0.002}, Eigen::Vector3d(0.3, 0.1, 0.9).normalized()};
  const vpHomogeneousMatrix wMp = eggDesired();
  const vpHomogeneousMatrix twin = mirrored(wMp, plane);
  EXPECT_NEAR(toEigen(twin.getRotationMatrix()).determinant(), 1.0, 1e-12);
  EXPECT_TRUE(twin.getRotationMatrix().isARotationMatrix());
  const vpHomogeneousMatrix back = mirrored(twin, plane);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(back[r][c], wMp[r][c], 1e-15) << r << ", " << c;
}

/** On the egg and on the lobed object, every twin of random poses (seed 19) in their planes of
 *  symmetry has the true section's features to the coverage's rounding. */
void expectSameSections(const ObjectConfig& c, const vpHomogeneousMatrix& wMp0) {
  const auto object = makeObject(c);
  ImageGeometry image;
  std::mt19937 rng(19u);
  const std::vector<MirrorPlane> planes = object->mirrorPlanes();
  ASSERT_EQ(planes.size(), 2u);  // y' and z': neither object is even in x'
  int compared = 0;
  for (int k = 0; k < 10; ++k) {
    const vpHomogeneousMatrix wMp = near(wMp0, rng);
    const TrueSection s = trueSection(*object, wMp, image);
    if (!s.cuts) continue;
    for (const MirrorPlane& plane : planes) {
      const TrueSection t = trueSection(*object, mirrored(wMp, plane), image);
      ASSERT_TRUE(t.cuts) << test::poseText(wMp);
      const Eigen::VectorXd fs = s.features.vector(6), ft = t.features.vector(6);
      EXPECT_LE((fs - ft).cwiseAbs().cwiseQuotient(fs.cwiseAbs()).maxCoeff(), 1e-9)
          << test::poseText(wMp) << "\nfeatures " << fs.transpose() << "\ntwin's " << ft.transpose();
      ++compared;
    }
  }
  EXPECT_GE(compared, 10);
}

TEST(MirrorTwins, SeeTheSameSectionOfTheEgg) {
  ObjectConfig c;
  c.shape = ShapeKind::egg;
  c.rotation_rad = {0.1, -0.2, 0.3};
  expectSameSections(c, eggDesired());
}

TEST(MirrorTwins, SeeTheSameSectionOfTheLobedObject) {
  ObjectConfig c;
  c.shape = ShapeKind::lobed;
  c.rotation_rad = {0.1, -0.2, 0.3};
  expectSameSections(c, eggDesired());
}

TEST(MirrorTwins, LeaveOutThePlaneAcrossTheDepthAndPutTheOneAcrossTheElevationFirst) {
  // The egg's model of config/egg_simulation.yaml, axis-aligned: x' lateral, y' depth, z' elevation.
  const EllipsoidNormalModel model(
      Ellipsoid({0.001, 0.039, 0.0005}, {0.021, 0.0125, 0.0105}, Eigen::Matrix3d::Identity()));
  const std::vector<MirrorPlane> planes = model.mirrorPlanes();
  ASSERT_EQ(planes.size(), 3u);
  const vpHomogeneousMatrix wMp = eggDesired();
  const std::vector<vpHomogeneousMatrix> twins = mirrorTwins(wMp, planes);
  ASSERT_EQ(twins.size(), 2u);                            // not the x'z' plane across the depth y
  auto normalOf = [&](const vpHomogeneousMatrix& twin) {  // the plane that made it: S (wtp − p) + p = wtp'
    const Eigen::Vector3d d = toEigen(twin.getTranslationVector()) - toEigen(wMp.getTranslationVector());
    return Eigen::Vector3d(d.normalized());
  };
  EXPECT_NEAR(std::abs(normalOf(twins[0]).z()), 1.0, 1e-12);  // z' first: across the elevation
  EXPECT_NEAR(std::abs(normalOf(twins[1]).x()), 1.0, 1e-12);
}

TEST(MirrorTwins, ThePlaneSearchGoesToTheTwinWhenASweepFindsNoPeakAndGivesUpAfterIt) {
  PlaneSearchConfig config;
  config.mirror_hops = 2;
  const MirrorPlane plane{{0.0, 0.04, 0.0}, Eigen::Vector3d::UnitZ()};
  const double ell = 0.01, gain = 0.3, dt = 0.04;
  PlaneSearch search(config, ell, 1 / dt, gain, {plane});
  Screw n0;
  n0 << 0, 0, 0.8, 0.6 / ell, 0, 0;
  vpHomogeneousMatrix wMp = eggDesired();
  const vpHomogeneousMatrix twin = mirrored(wMp, plane);
  auto move = [&](const Screw& v) {
    wMp = wMp * vpExponentialMap::direct(vpColVector({v(0), v(1), v(2), v(3), v(4), v(5)}), dt);
  };
  auto frame = [&] {
    SearchFrame f;
    f.wMp = wMp;
    f.n = n0;
    f.ncc = 0.02;  // nowhere the taught plane
    return f;
  };
  search.start();
  int frames = 0;
  while (search.phase() == SearchPhase::sweep && ++frames < 100000) move(search.step(frame()));
  ASSERT_EQ(search.phase(), SearchPhase::hop);
  EXPECT_EQ(search.hops(), 1);
  vpHomogeneousMatrix origin = wMp;
  while (search.phase() == SearchPhase::hop && ++frames < 200000) move(search.step(frame()));
  ASSERT_EQ(search.phase(), SearchPhase::approach);  // the five features' law takes over
  const Eigen::Vector3d dt_m = toEigen(wMp.getTranslationVector()) - toEigen(twin.getTranslationVector());
  const vpColVector xi = vpExponentialMap::inverse(wMp.inverse() * twin, 1.0);
  EXPECT_LE(std::hypot(dt_m.norm(), ell * std::sqrt(xi[3] * xi[3] + xi[4] * xi[4] + xi[5] * xi[5])),
            10 * config.tolerance_m)
      << "from " << test::poseText(origin) << "\nto " << test::poseText(wMp) << "\ntwin " << test::poseText(twin);
  search.start();
  while (search.phase() == SearchPhase::sweep && ++frames < 300000) move(search.step(frame()));
  EXPECT_EQ(search.phase(), SearchPhase::done);  // one plane, one twin: none left
  EXPECT_FALSE(search.found());
  EXPECT_EQ(search.step(frame()), Screw::Zero());
}

TEST(MirrorTwins, AHopThatBringsTheSectionNearTheBorderEndsTheSearchWithoutAPeak) {
  PlaneSearchConfig config;
  config.mirror_hops = 2;
  const MirrorPlane plane{{0.0, 0.04, 0.0}, Eigen::Vector3d::UnitZ()};
  const double ell = 0.01, dt = 0.04;
  PlaneSearch search(config, ell, 1 / dt, ServoConfig().gain, {plane});
  Screw n0;
  n0 << 0, 0, 0.8, 0.6 / ell, 0, 0;
  vpHomogeneousMatrix wMp = eggDesired();
  SearchFrame f;
  f.n = n0;
  f.ncc = 0.02;
  search.start();
  for (int k = 0; k < 100000 && search.phase() == SearchPhase::sweep; ++k) {
    f.wMp = wMp;
    const Screw v = search.step(f);
    wMp = wMp * vpExponentialMap::direct(vpColVector({v(0), v(1), v(2), v(3), v(4), v(5)}), dt);
  }
  ASSERT_EQ(search.phase(), SearchPhase::hop);
  f.wMp = wMp;
  EXPECT_NE(search.step(f), Screw::Zero());  // on its way
  f.near_border = true;
  EXPECT_EQ(search.step(f), Screw::Zero());
  EXPECT_EQ(search.phase(), SearchPhase::done);
  EXPECT_FALSE(search.found());
  EXPECT_TRUE(search.hopCutShort());
  EXPECT_EQ(search.hops(), 1);
}

}  // namespace
}  // namespace usvs
