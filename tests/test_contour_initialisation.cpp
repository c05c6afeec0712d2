// The automatic initial circle (ContourInitialisation.h) on the first frames the closed loop
// starts from: seeded starts within ±8 mm and ±15° of each config's desired pose whose true
// section lies wholly inside the image with at least 1000 px (the draw of the campaigns,
// python/usvs_tools/poses.py), on the noisy B-scan the loop acquires. Parts of those images
// lie outside the volume (black); the object may be small and faint near its tip.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>
#include <sstream>

#include "scenes.h"
#include "usvs/ContourInitialisation.h"
#include "usvs/GroundTruth.h"
#include "usvs/PolarContour.h"
#include "usvs/Preprocessing.h"
#include "usvs/Simulator.h"

#include <visp3/core/vpThetaUVector.h>

using namespace usvs;
using usvs::test::noisyDisc;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kStarts = 60;

using test::Scene;

/** probe.desired moved by \p dt in the world [m] and turned by the θu vector \p dr [rad]
 *  about the probe's own axes (poses.perturbed). */
vpHomogeneousMatrix perturbed(const Pose& desired, const Eigen::Vector3d& dt, const Eigen::Vector3d& dr) {
  vpHomogeneousMatrix wMp =
      desired.matrix() * vpHomogeneousMatrix(vpTranslationVector(), vpThetaUVector(dr.x(), dr.y(), dr.z()));
  for (int i = 0; i < 3; ++i) wMp[i][3] += dt(i);
  return wMp;
}

/** A true section wholly inside the image (no coverage on the border) of ≥ 1000 px. */
bool startable(const TrueSection& t) {
  if (!t.cuts) return false;
  const cv::Mat1f& c = t.coverage.pixels;
  const double total = cv::sum(c)[0], inner = cv::sum(c(cv::Rect(1, 1, c.cols - 2, c.rows - 2)))[0];
  return total >= 1000.0 && inner == total;
}

/** Counts the starts whose initial circle is centred inside the true section with a radius
 *  within [0.5, 2] of its equivalent radius: where the contour then converges (the far
 *  circles of test_polar_contour are up to 2× and 20 % off). Prints every miss. */
int goodInitialCircles(const std::string& file) {
  Scene& s = test::sceneOfConfig(file);
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> U(-1, 1);
  int good = 0, starts = 0;
  while (starts < kStarts) {
    const vpHomogeneousMatrix wMp = perturbed(s.config.probe.desired, Eigen::Vector3d(U(rng), U(rng), U(rng)) * 8e-3,
                                              Eigen::Vector3d(U(rng), U(rng), U(rng)) * 15 * kDeg);
    const TrueSection truth = trueSection(*s.simulator->object(), wMp, s.config.image);
    if (!startable(truth)) continue;
    ++starts;
    const BScan image = s.simulator->slicer().acquire(wMp);
    std::string why;
    const std::optional<Circle> circle = automaticInitialCircle(image, s.contour(), &why);
    const double area = cv::sum(truth.coverage.pixels)[0], radius = std::sqrt(area / M_PI);
    std::ostringstream miss;
    if (!circle) {
      miss << "no circle: " << why;
    } else {
      const cv::Point c(int(std::lround(circle->centre_px.x())), int(std::lround(circle->centre_px.y())));
      const bool inside =
          c.inside(cv::Rect(0, 0, image.pixels.cols, image.pixels.rows)) && truth.coverage.pixels(c) > 0.5f;
      const double ratio = circle->radius_px / radius;
      if (inside && ratio >= 0.5 && ratio <= 2.0) {
        ++good;
        continue;
      }
      miss << "circle (" << circle->centre_px.transpose() << ") r " << circle->radius_px << " px; section centroid ("
           << truth.features.xg / image.geometry.pixel_m + (image.pixels.cols - 1) / 2.0 << ", "
           << truth.features.yg / image.geometry.pixel_m << ") r " << radius << " px";
    }
    std::cout << "  " << file << " start " << starts << " wMp translation [" << wMp.getTranslationVector().t()
              << "] θu [" << vpThetaUVector(wMp).t() << "]: " << miss.str() << "\n";
  }
  std::cout << file << ": " << good << "/" << kStarts << " good initial circles\n";
  return good;
}

}  // namespace

TEST(AutomaticInitialCircle, FindsTheEggAtEveryStartOfTheCampaigns) {
  EXPECT_EQ(goodInitialCircles("egg_simulation.yaml"), kStarts);
}

TEST(AutomaticInitialCircle, FindsTheEllipsoidAtEveryStartOfTheCampaigns) {
  EXPECT_EQ(goodInitialCircles("ellipsoid_exact.yaml"), kStarts);
}

TEST(AutomaticInitialCircle, FindsTheHeartInWaterAtEveryStartOfTheCampaigns) {
  EXPECT_EQ(goodInitialCircles("heart_exvivo.yaml"), kStarts);
}

TEST(SeedCircle, EstimatesTheRadiusFromAPointOffCentre) {
  // From a click 12 px off the centre of a disc of radius 40, the median edge distance over
  // the rays is close to the radius; the circle takes 0.8 of it, inside the object.
  for (const auto& [inside, outside] : {std::pair{30, 170}, std::pair{190, 60}}) {
    const BScan image = noisyDisc(inside, outside, 40, 5, 8);
    std::string why;
    const std::optional<Circle> c = seedCircle(image, ContourParameters{}, {140, 124}, &why);
    ASSERT_TRUE(c) << why;
    EXPECT_EQ(c->centre_px, Eigen::Vector2d(140, 124));
    EXPECT_NEAR(c->radius_px, 0.8 * 40, 0.1 * 40) << inside << " in " << outside;
  }
}

TEST(SeedCircle, RaysStopWhereTheScanEnds) {
  // The same disc, the scan region cut 20 px beyond its right edge: the rays that leave
  // the scan do not see the black outside as an edge.
  BScan image = noisyDisc(30, 170, 40, 5, 8);
  image.scan = cv::Mat1b(image.pixels.size(), uchar(255));
  image.scan.colRange(188, image.pixels.cols).setTo(0);
  image.pixels.colRange(188, image.pixels.cols).setTo(0);
  std::string why;
  const std::optional<Circle> c = seedCircle(image, ContourParameters{}, {128, 128}, &why);
  ASSERT_TRUE(c) << why;
  EXPECT_NEAR(c->radius_px, 0.8 * 40, 0.1 * 40);
}

TEST(SeedCircle, RefusesASeedOutsideTheScan) {
  BScan image = noisyDisc(30, 170, 40, 5, 8);
  image.scan = cv::Mat1b(image.pixels.size(), uchar(0));
  std::string why;
  EXPECT_FALSE(seedCircle(image, ContourParameters{}, {128, 128}, &why));
  EXPECT_NE(why.find("outside the image or its scan region"), std::string::npos) << why;
  EXPECT_FALSE(seedCircle(noisyDisc(30, 170, 40, 5, 8), ContourParameters{}, {-3, 128}, &why));
}

TEST(UserCircle, ACircleSmallerThanTheCollapseRadiusStartsAtIt) {
  // An 8 px circle drawn inside a disc of radius 22 would stop `collapsed` (min_radius_px 12)
  // before its first step; started at 12 px, the curve grows to the disc.
  ContourParameters c;
  c.min_radius_px = 12;
  const Circle small = userCircle({128, 128}, 8, c);
  EXPECT_EQ(small.centre_px, Eigen::Vector2d(128, 128));
  EXPECT_EQ(small.radius_px, c.min_radius_px);
  EXPECT_EQ(userCircle({128, 128}, 25, c).radius_px, 25);
  const BScan image = noisyDisc(30, 170, 22, 5, 8);
  Preprocessor pre(c);
  PolarContour contour(c);
  contour.initCircle(small.centre_px, small.radius_px);
  const ContourReport r = contour.segment(pre.intensity(image));
  EXPECT_EQ(r.status, ContourStatus::converged) << r.message;
  EXPECT_NEAR(contour.momentsPx().m00 / (M_PI * 22 * 22), 1.0, 0.03) << r.message;
}
