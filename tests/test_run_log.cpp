// RunLog's drawing: contours drawn at their sub-pixel positions; log.csv's columns.
#include <algorithm>

#include <gtest/gtest.h>

#include "usvs/RunLog.h"

using namespace usvs;

TEST(RunLogDrawing, DrawPointKeepsSubPixelPositions) {
  const double step = 1.0 / (1 << kDrawShift);
  for (const Eigen::Vector2d p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(10.25, 3.5), Eigen::Vector2d(255, 127.9375)}) {
    const cv::Point d = drawPoint(p);
    EXPECT_NEAR(d.x * step, p.x(), 0.5 * step) << p.transpose();
    EXPECT_NEAR(d.y * step, p.y(), 0.5 * step) << p.transpose();
  }
  const std::vector<cv::Point> poly = drawPolyline({{1.5, 2.5}, {3.0, 4.0}});
  ASSERT_EQ(poly.size(), 2u);
  EXPECT_EQ(poly[1], drawPoint({3.0, 4.0}));
}

TEST(RunLogDrawing, ContoursAreDrawnWhereTheyLie) {
  // A square of side 40 px with its top edge at v = 60.25: drawn on row 60, green for the
  // current contour and red for the desired one, nothing far from the edges.
  const ImageGeometry g;
  const BScan black(cv::Mat1b(g.height, g.width, uchar(0)), g);
  const std::vector<Eigen::Vector2d> current{{100.5, 60.25}, {140.5, 60.25}, {140.5, 100.25}, {100.5, 100.25}};
  std::vector<Eigen::Vector2d> desired;
  for (const Eigen::Vector2d& p : current) desired.push_back(p + Eigen::Vector2d(0, 80));
  const cv::Mat3b colour = drawContours(black, current, desired);
  EXPECT_GT(colour(60, 120)[1], 100);  // green channel on the current contour's top edge
  EXPECT_EQ(colour(60, 120)[2], 0);
  EXPECT_GT(colour(140, 120)[2], 100);             // red channel on the desired contour's top edge
  EXPECT_EQ(colour(80, 120), cv::Vec3b(0, 0, 0));  // inside the current square
  EXPECT_EQ(colour(30, 120), cv::Vec3b(0, 0, 0));
}

TEST(RunLogColumns, SixFeaturesAddSkewAfterL1AndKeepTheFiveFeatureColumnsOtherwise) {
  const std::vector<std::string> five = CsvRunLog::columns(), six = CsvRunLog::columns(6);
  ASSERT_EQ(six.size(), five.size() + 3);
  auto after = [&](const std::string& name) { return *(std::find(six.begin(), six.end(), name) + 1); };
  EXPECT_EQ(after("l1"), "skew");
  EXPECT_EQ(after("l1_d"), "skew_d");
  EXPECT_EQ(after("l1_true"), "skew_true");
  std::vector<std::string> without;
  for (const std::string& c : six)
    if (c.rfind("skew", 0) != 0) without.push_back(c);
  EXPECT_EQ(without, five);
}
