// FixedPointMean: the running 16-bit mean against the exact double-precision weighted mean,
// within the rounding error its header states.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "usvs/FixedPointMean.h"

using namespace usvs;

TEST(FixedPointMean, StaysWithinItsStatedRoundingErrorOfTheExactMean) {
  std::mt19937 random(3);
  std::uniform_real_distribution<float> weight(0.002f, 1.0f);
  std::uniform_int_distribution<int> count(1, 200), grey(0, 255), spread(0, 60);
  double worst_rounding = 0, worst_total = 0, total_error = 0;
  int sequences = 0;
  for (int s = 0; s < 3000; ++s) {
    const int n = count(random), centre = grey(random), half = spread(random);
    std::uint16_t m = 0, a = 0;
    double sum_wg = 0, sum_w = 0, sum_rg = 0, sum_r = 0;
    int lo = 255, hi = 0, added = 0;
    for (int k = 0; k < n; ++k) {
      const float w = weight(random);
      const int g = std::clamp(centre + grey(random) % (2 * half + 1) - half, 0, 255);
      const std::uint32_t r = FixedPointMean::quantisedWeight(w);
      if (r == 0) continue;
      FixedPointMean::add(m, a, r, std::uint32_t(g));
      sum_wg += double(w) * g, sum_w += w, sum_rg += double(r) * g, sum_r += r;
      lo = std::min(lo, g), hi = std::max(hi, g), ++added;
    }
    if (!added) continue;
    ASSERT_EQ(a, sum_r);  // no saturation here: at most 200 pixels
    const double stored = m / 256.0, exact = sum_wg / sum_w, quantised = sum_rg / sum_r;
    // Rounding: ≤ N/512 grey from the mean under the quantised weights.
    const double rounding = std::abs(stored - quantised);
    EXPECT_LE(rounding, added / 512.0) << s;
    // Weight quantisation: ≤ N·max|g − mean| / (2·Σr) more from the exact mean.
    const double dev = std::max(hi - exact, exact - lo);
    EXPECT_LE(std::abs(stored - exact), added / 512.0 + added * dev / (2 * sum_r) + 1e-9) << s;
    // The output grey: the exact mean rounded, or one level off when it lies near a half.
    EXPECT_LE(std::abs(FixedPointMean::grey(m) - exact), 0.5 + added / 512.0 + added * dev / (2 * sum_r)) << s;
    worst_rounding = std::max(worst_rounding, rounding);
    worst_total = std::max(worst_total, std::abs(stored - exact));
    total_error += std::abs(stored - exact);
    ++sequences;
  }
  // In practice far below the bounds: errors of opposite signs cancel.
  EXPECT_LT(total_error / sequences, 0.05);
  RecordProperty("worst_rounding_grey", std::to_string(worst_rounding));
  RecordProperty("worst_error_grey", std::to_string(worst_total));
  RecordProperty("mean_error_grey", std::to_string(total_error / sequences));
}

TEST(FixedPointMean, StartsExactAndSaturatesIntoAConvexCombination) {
  std::uint16_t m = 0, a = 0;
  FixedPointMean::add(m, a, 37, 201);
  EXPECT_EQ(m, 201 * 256);
  EXPECT_EQ(a, 37);
  for (int k = 0; k < 1000; ++k) FixedPointMean::add(m, a, FixedPointMean::kOne, k % 2 ? 10u : 30u);
  EXPECT_EQ(a, FixedPointMean::kMaxWeight);
  // The running average over the last ≈ 256 pixels, its rounding within 65535/(512·r) grey.
  EXPECT_NEAR(m / 256.0, 20.0, 0.5);
  FixedPointMean::add(m, a, FixedPointMean::kOne, 255);
  EXPECT_LE(m, 255 * 256);
  EXPECT_EQ(FixedPointMean::grey(255 * 256), 255);
  EXPECT_EQ(FixedPointMean::grey(127), 0);
  EXPECT_EQ(FixedPointMean::grey(128), 1);
}
