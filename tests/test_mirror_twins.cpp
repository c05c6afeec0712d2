/** Tests of the mirror twins (MirrorTwins.h, M1): the twin of a pose in a plane of symmetry of
 *  the object sees the same section, and the twins a probe can reach come in their order; the
 *  plane search goes to them when a sweep finds no peak (PlaneSearch.h, S3), once more from the
 *  swept pose nearest the twin when the way there nears the image's border. */
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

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

/** ‖D log(aM_b)‖ [m] for D = diag(1, 1, 1, ℓ, ℓ, ℓ) (PlaneSearch.h). */
double distance(const vpHomogeneousMatrix& a, const vpHomogeneousMatrix& b, double ell) {
  const vpColVector xi = vpExponentialMap::inverse(a.inverse() * b, 1.0);
  return std::hypot(xi.extract(0, 3).frobeniusNorm(), ell * xi.extract(3, 3).frobeniusNorm());
}

/** A plane search about the egg's probe.desired along a fixed n, one mirror plane, and ρ nowhere
 *  the taught plane's, with the robot doing exactly what it is told. */
struct NoPeakSearch {
  PlaneSearchConfig config = [] {
    PlaneSearchConfig c;
    c.mirror_hops = 2;
    return c;
  }();
  MirrorPlane plane{{0.0, 0.04, 0.0}, Eigen::Vector3d::UnitZ()};
  double ell = 0.01, dt = 0.04;
  PlaneSearch search{config, ell, 1 / dt, ServoConfig().gain, [this] { return std::vector<MirrorPlane>{plane}; }};
  vpHomogeneousMatrix wMp = eggDesired();
  vpHomogeneousMatrix twin = mirrored(wMp, plane);
  bool near_border = false;
  std::vector<vpHomogeneousMatrix> swept, hopped;  ///< the poses of the sweep and its returns; of the hop

  SearchFrame frame() const {
    SearchFrame f;
    f.wMp = wMp;
    f.n << 0, 0, 0.8, 0.6 / ell, 0, 0;
    f.ncc = 0.02;
    f.near_border = near_border;
    return f;
  }
  void step() {
    if (search.phase() == SearchPhase::sweep || search.phase() == SearchPhase::back) swept.push_back(wMp);
    if (search.phase() == SearchPhase::hop) hopped.push_back(wMp);
    const Screw v = search.step(frame());
    wMp = wMp * vpExponentialMap::direct(vpColVector({v(0), v(1), v(2), v(3), v(4), v(5)}), dt);
  }
  /** Steps while in \p phase, at most \p frames. */
  void stepWhile(SearchPhase phase, int frames = 100000) {
    for (int k = 0; k < frames && search.phase() == phase; ++k) step();
  }
  /** The distance [m] of \p pose to the nearest pose of \p poses. */
  double nearest(const vpHomogeneousMatrix& pose, const std::vector<vpHomogeneousMatrix>& poses) const {
    double d = INFINITY;
    for (const vpHomogeneousMatrix& p : poses) d = std::min(d, distance(pose, p, ell));
    return d;
  }
};

TEST(MirrorTwins, ThePlaneSearchGoesToTheTwinWhenASweepFindsNoPeakAndGivesUpAfterIt) {
  NoPeakSearch s;
  s.search.start();
  s.stepWhile(SearchPhase::sweep);
  ASSERT_EQ(s.search.phase(), SearchPhase::hop);  // from where the sweep ended
  EXPECT_EQ(s.search.hops(), 1);
  const vpHomogeneousMatrix origin = s.wMp;
  s.stepWhile(SearchPhase::hop, 200000);
  ASSERT_EQ(s.search.phase(), SearchPhase::approach);  // the five features' law takes over
  EXPECT_LE(distance(s.wMp, s.twin, s.ell), 10 * s.config.tolerance_m)
      << "from " << test::poseText(origin) << "\nto " << test::poseText(s.wMp) << "\ntwin " << test::poseText(s.twin);
  s.search.start();
  s.stepWhile(SearchPhase::sweep);
  EXPECT_EQ(s.search.phase(), SearchPhase::done);  // one plane, one twin: none left
  EXPECT_FALSE(s.search.found());
  EXPECT_EQ(s.search.step(s.frame()), Screw::Zero());
}

TEST(MirrorTwins, ThePlaneSearchTakesTheModelsPlanesOfSymmetryAtItsFirstHop) {
  NoPeakSearch s;
  s.search.start();
  s.stepWhile(SearchPhase::sweep, 10);
  s.plane.point_m.z() += 2e-3;  // a model refitted during the sweep (model.kind refined)
  s.twin = mirrored(eggDesired(), s.plane);
  s.stepWhile(SearchPhase::sweep);
  ASSERT_EQ(s.search.phase(), SearchPhase::hop);
  s.stepWhile(SearchPhase::hop, 200000);
  ASSERT_EQ(s.search.phase(), SearchPhase::approach);
  EXPECT_LE(distance(s.wMp, s.twin, s.ell), 10 * s.config.tolerance_m) << "twin " << test::poseText(s.twin);
}

TEST(MirrorTwins, AHopCutShortRetracesItsWayToTheSweptPoseNearestTheTwinAndEndsTheSearchWhenCutShortAgain) {
  NoPeakSearch s;
  s.search.start();
  s.stepWhile(SearchPhase::sweep);
  ASSERT_EQ(s.search.phase(), SearchPhase::hop);
  const double nearest = s.nearest(s.twin, s.swept);
  ASSERT_GT(distance(s.wMp, s.twin, s.ell), nearest + 1e-3) << "the sweep ends at its pose nearest the twin";
  for (int k = 0; k < 50; ++k) s.step();  // on its way
  ASSERT_EQ(s.search.phase(), SearchPhase::hop);
  s.near_border = true;
  s.step();
  ASSERT_EQ(s.search.phase(), SearchPhase::retrace);
  EXPECT_FALSE(s.search.hopCutShort());
  std::vector<vpHomogeneousMatrix> way = s.swept;
  way.insert(way.end(), s.hopped.begin(), s.hopped.end());
  double worst_off_way = 0;
  for (int k = 0; k < 100000 && s.search.phase() == SearchPhase::retrace; ++k) {
    s.step();  // near the border where it turned, and the retrace goes back all the same
    worst_off_way = std::max(worst_off_way, s.nearest(s.wMp, way));
    s.near_border = false;
  }
  ASSERT_EQ(s.search.phase(), SearchPhase::hop);
  EXPECT_LE(worst_off_way, 0.2e-3) << "the retrace leaves the way it came";
  EXPECT_LE(distance(s.wMp, s.twin, s.ell), nearest + 10 * s.config.tolerance_m)
      << "the second hop starts at " << test::poseText(s.wMp) << ", not at the swept pose nearest the twin "
      << test::poseText(s.twin);
  s.step();
  ASSERT_EQ(s.search.phase(), SearchPhase::hop);
  s.near_border = true;
  EXPECT_EQ(s.search.step(s.frame()), Screw::Zero());
  EXPECT_EQ(s.search.phase(), SearchPhase::done);
  EXPECT_FALSE(s.search.found());
  EXPECT_TRUE(s.search.hopCutShort());
  EXPECT_EQ(s.search.hops(), 1);
}

}  // namespace
}  // namespace usvs
