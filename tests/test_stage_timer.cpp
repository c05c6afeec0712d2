#include <gtest/gtest.h>

#include <stdexcept>

#include "usvs/StageTimer.h"

using namespace usvs;

TEST(StageTimer, QuantileOfSumAddsTheStagesTimeByTime) {
  StageTimer timer;
  // preprocess 1, 2, 3, 4, 10 and contour 5, 1, 4, 2, 0: sums 6, 3, 7, 6, 10.
  for (const double ms : {1.0, 2.0, 3.0, 4.0, 10.0}) timer.add(Stage::preprocess, ms);
  for (const double ms : {5.0, 1.0, 4.0, 2.0, 0.0}) timer.add(Stage::contour, ms);
  EXPECT_EQ(timer.quantileOfSum({Stage::preprocess, Stage::contour}, 0.5), 6.0);
  EXPECT_EQ(timer.quantileOfSum({Stage::preprocess, Stage::contour}, 0.0), 3.0);
  EXPECT_EQ(timer.quantileOfSum({Stage::preprocess, Stage::contour}, 1.0), 10.0);
  // Not the sum of the medians (3 + 2 = 5).
  EXPECT_NE(timer.quantileOfSum({Stage::preprocess, Stage::contour}, 0.5),
            timer.median(Stage::preprocess) + timer.median(Stage::contour));
  EXPECT_EQ(timer.quantileOfSum({Stage::preprocess}, 0.5), timer.median(Stage::preprocess));
}

TEST(StageTimer, QuantileOfSumOfStagesTimedApartIsAnError) {
  StageTimer timer;
  timer.add(Stage::preprocess, 1.0);
  timer.add(Stage::preprocess, 2.0);
  timer.add(Stage::contour, 1.0);
  EXPECT_THROW(timer.quantileOfSum({Stage::preprocess, Stage::contour}, 0.5), std::logic_error);
  EXPECT_THROW(timer.quantileOfSum({Stage::slice, Stage::contour}, 0.5), std::logic_error);
  EXPECT_EQ(StageTimer().quantileOfSum({Stage::preprocess, Stage::contour}, 0.5), 0.0);
}
