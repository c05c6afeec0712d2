// SectionTracker: the statuses of one frame's measurement, cold start and tracking.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "scenes.h"
#include "usvs/SectionTracker.h"

using namespace usvs;
using usvs::test::noisyDisc;

namespace {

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
  const BScan image = noisyDisc(40, 180, 30, 3, 6);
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

namespace {

/** \p image with its pixels moved by (\p du, \p dv) [px], the border replicated. */
BScan shifted(const BScan& image, double du, double dv) {
  const cv::Matx23d M(1, 0, du, 0, 1, dv);
  BScan out(image.geometry);
  cv::warpAffine(image.pixels, out.pixels, M, image.pixels.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace

TEST(SectionTracker, TracksOnTheBandItReadsAndOnTheWholeFrameWhenTheObjectJumpsOutOfIt) {
  // The tracker computes the maps on the band the previous contour reads; its contour is that
  // of the whole frame's maps, both for a small motion (within the band) and for a jump of
  // 2.5 band widths, where the band's contour reads beyond its region and the frame is
  // tracked again on the whole frame.
  const BScan first = noisyDisc(40, 180, 30, 3, 6);
  const ContourParameters config;
  for (const double jump_px : {3.0, 2.5 * config.band_px}) {
    SectionTracker tracker{config};
    EllipsoidNormalModel model = sphereModel();
    tracker.startFrom(Circle{{128, 128}, 36});
    ASSERT_TRUE(tracker.measure(first, vpHomogeneousMatrix(), model).ok());
    const BScan next = shifted(first, jump_px, -0.5 * jump_px);

    Preprocessor pre(config);
    PolarContour whole(config), band(config);
    whole.initCircle({128, 128}, 36);
    ASSERT_TRUE(whole.segment(pre.intensity(first)).ok());
    band.setSnake(whole.snake());
    const ContourReport on_band = band.track(pre.intensity(next, whole.reach(config.band_px)));
    EXPECT_EQ(on_band.outside_region, jump_px > config.band_px) << "jump " << jump_px << " px";
    const ContourReport on_frame = whole.track(pre.intensity(next));
    ASSERT_TRUE(on_frame.ok()) << on_frame.message;
    EXPECT_FALSE(on_frame.outside_region);

    const SectionMeasurement m = tracker.measure(next, vpHomogeneousMatrix(), model);
    ASSERT_TRUE(m.ok()) << m.report.message;
    EXPECT_EQ(m.contour_px, whole.pointsPx()) << "jump " << jump_px << " px";
    EXPECT_LT((whole.centroidPx() - Eigen::Vector2d(128 + jump_px, 128 - 0.5 * jump_px)).norm(), 0.5);
  }
}

TEST(PolarContour, TheEdgeFitRefinesEachFrameButIsNeverFedBackIntoTheTrackedCurve) {
  // A disc moved along a path and back: the snake of a contour with the edge fit evolves exactly
  // as that of the same contour without it, so the tracked curve does not depend on what the
  // fits did to the frames before (they accumulated along the path when fed back).
  const BScan first = noisyDisc(40, 180, 30, 3, 6);
  ContourParameters with_fit;
  ASSERT_GT(with_fit.edge_fit.iterations, 0);
  ContourParameters without_fit = with_fit;
  without_fit.edge_fit.iterations = 0;
  Preprocessor pre(with_fit);
  PolarContour fitted(with_fit), plain(without_fit);
  fitted.initCircle({128, 128}, 36);
  plain.initCircle({128, 128}, 36);
  ASSERT_TRUE(fitted.segment(pre.intensity(first)).ok());
  ASSERT_TRUE(plain.segment(pre.intensity(first)).ok());
  double largest_fit_motion = 0;
  for (const double du : {0.4, 0.8, 1.2, 1.6, 1.2, 0.8, 0.4, 0.0}) {
    const IntensityMaps& maps = pre.intensity(shifted(first, du, -0.5 * du));
    ASSERT_TRUE(fitted.track(maps).ok()) << "shift " << du;
    ASSERT_TRUE(plain.track(maps).ok()) << "shift " << du;
    EXPECT_EQ(fitted.snake().centre_px, plain.curve().centre()) << "shift " << du;
    EXPECT_EQ(fitted.snake().q, plain.curve().q()) << "shift " << du;
    largest_fit_motion = std::max(largest_fit_motion, (fitted.curve().q() - fitted.snake().q).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(largest_fit_motion, 1e-3) << "the edge fit must have moved the measured curve";
}
