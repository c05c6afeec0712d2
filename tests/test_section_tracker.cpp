// SectionTracker: the statuses of one frame's measurement, cold start and tracking.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "usvs/SectionTracker.h"

using namespace usvs;

namespace {

/** A dark disc of radius \p radius_px at the image centre in bright speckle-free tissue, with
 *  white noise (seeded): the simplest B-scan with an object. */
BScan discScan(int inside, int outside, double radius_px) {
  const ImageGeometry g;
  cv::Mat1b img(g.height, g.width, uchar(outside));
  cv::circle(img, cv::Point(g.width / 2, g.height / 2), int(std::lround(radius_px)), cv::Scalar(inside), cv::FILLED);
  cv::Mat1f noise(img.size());
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  cv::Mat1f f;
  img.convertTo(f, CV_32F);
  f += noise;
  f.convertTo(img, CV_8U);
  return BScan(img, g);
}

EllipsoidNormalModel sphereModel() {
  return EllipsoidNormalModel(Ellipsoid({0, 0.025, 0}, {0.01, 0.01, 0.01}, Eigen::Matrix3d::Identity()));
}

}  // namespace

TEST(SectionTracker, AnImageWithoutAnObjectReportsNoInitialCircle) {
  // A uniform frame: the automatic initialisation has no region to start from. That is not
  // a contour that failed on low contrast: no contour was started at all.
  const ImageGeometry g;
  const BScan uniform(cv::Mat1b(g.height, g.width, uchar(120)), g);
  SectionTracker tracker{ContourParameters{}};
  EllipsoidNormalModel model = sphereModel();
  const SectionMeasurement m = tracker.measure(uniform, vpHomogeneousMatrix(), model);
  EXPECT_EQ(m.report.status, ContourStatus::no_initial_circle) << m.report.message;
  EXPECT_STREQ(toString(m.report.status), "no_initial_circle");
  EXPECT_NE(m.report.message.find("no object to start the contour on"), std::string::npos) << m.report.message;
  EXPECT_FALSE(m.ok());
}

TEST(SectionTracker, SegmentsColdThenTracks) {
  const BScan image = discScan(40, 180, 30);
  SectionTracker tracker{ContourParameters{}};
  EllipsoidNormalModel model = sphereModel();
  const SectionMeasurement first = tracker.measure(image, vpHomogeneousMatrix(), model);
  ASSERT_TRUE(first.ok()) << first.report.message;
  const double true_area = M_PI * std::pow(30 * image.geometry.pixel_m, 2);
  EXPECT_NEAR(first.s.a / true_area, 1.0, 0.03);
  const SectionMeasurement second = tracker.measure(image, vpHomogeneousMatrix(), model);
  ASSERT_TRUE(second.ok()) << second.report.message;
  // Tracking starts from the converged curve: far fewer steps than the cold start.
  EXPECT_LT(second.report.iterations, first.report.iterations);
  EXPECT_NEAR(second.s.a / first.s.a, 1.0, 0.01);
}
