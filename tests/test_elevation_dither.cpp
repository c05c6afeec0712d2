/** Tests of the elevation dither of the online estimate (ElevationDither.h): it starts at
 *  rest, follows (1) with the side s = +1 while the area grows, turns to s = −1 when the area
 *  shrank over the decision frames (or grew, for a contour at the image border), starts the
 *  new side from rest, and sweeps 0 → 2A → 0. */
#include <cmath>

#include <gtest/gtest.h>

#include "usvs/ElevationDither.h"

namespace usvs {
namespace {

constexpr double kDt = 1.0 / 25;
/** A contour well inside the image [px from the border]. */
constexpr double kFar = 50.0;

OnlineModelConfig dither(double amplitude_m, double hz) {
  OnlineModelConfig c;
  c.excitation_m = amplitude_m;
  c.excitation_hz = hz;
  return c;
}

/** v_z of (1) at frame k after the start (or the decision). */
double expected(double side, double amplitude_m, double hz, int k) {
  const double omega = 2 * M_PI * hz;
  return side * amplitude_m * omega * std::sin(omega * kDt * k);
}

TEST(ElevationDither, StartsAtRestAndKeepsItsSideWhileTheAreaGrows) {
  ElevationDither d(dither(1e-3, 0.5), kDt);
  double z = 0.0, z_max = 0.0, v_max = 0.0;
  const int period = static_cast<int>(std::lround(1 / (0.5 * kDt)));
  for (int k = 0; k < period; ++k) {
    const double v = d.next(1e-4 * (1 + 0.01 * k), kFar);  // the area grows with the motion
    EXPECT_NEAR(v, expected(1.0, 1e-3, 0.5, k), 1e-15) << "frame " << k;
    z += v * kDt;
    z_max = std::max(z_max, z);
    v_max = std::max(v_max, std::abs(v));
  }
  EXPECT_EQ(d.side(), 1.0);
  EXPECT_GT(z_max, 1.9e-3);  // to 2A and back: one period of (1)
  EXPECT_LE(z_max, 2e-3 + 1e-6);
  EXPECT_NEAR(z, 0.0, 1e-9);
  EXPECT_LE(v_max, 1e-3 * 2 * M_PI * 0.5 + 1e-15);  // at most A·2πf
}

TEST(ElevationDither, TurnsToTheOtherSideWhenTheAreaShrinks) {
  ElevationDither d(dither(1e-3, 0.5), kDt);
  double previous = 0.0;
  for (int k = 0; k < ElevationDither::kDecisionFrames + 10; ++k) {
    const double v = d.next(1e-4 * (1 - 0.01 * k), kFar);  // towards the tip: the area falls
    if (k < ElevationDither::kDecisionFrames) {
      EXPECT_GE(v, 0.0) << "frame " << k;
    } else {
      EXPECT_LE(v, 0.0) << "frame " << k;
      EXPECT_NEAR(v, expected(-1.0, 1e-3, 0.5, k - ElevationDither::kDecisionFrames), 1e-15) << "frame " << k;
    }
    // The speed changes by at most A·ω²·dt a frame, except at the turn: there the new side
    // starts at rest, from the speed reached over the decision frames.
    const double omega = 2 * M_PI * 0.5;
    const double step = k == ElevationDither::kDecisionFrames
                            ? 1e-3 * omega * std::sin(omega * kDt * (ElevationDither::kDecisionFrames - 1))
                            : 1e-3 * omega * omega * kDt;
    EXPECT_LE(std::abs(v - previous), step * (1 + 1e-9)) << "frame " << k;
    previous = v;
  }
  EXPECT_EQ(d.side(), -1.0);
}

TEST(ElevationDither, DecidesFromTheFirstTrackedFrameNotTheColdStart) {
  // The cold start's area (frame 0) is far above the others: only frames 1 and later count.
  ElevationDither d(dither(1e-3, 0.5), kDt);
  const double areas[] = {5e-4, 1.00e-4, 1.01e-4, 1.02e-4, 1.03e-4, 1.04e-4};
  for (const double a : areas) d.next(a, kFar);
  EXPECT_EQ(d.side(), 1.0);
}

TEST(ElevationDither, ShrinksASectionThatReachesTheImageBorder) {
  const double near = ElevationDither::kBorderMarginPx - 1;
  ElevationDither growing(dither(1e-3, 0.5), kDt), shrinking(dither(1e-3, 0.5), kDt);
  for (int k = 0; k <= ElevationDither::kDecisionFrames; ++k) {
    growing.next(1e-4 * (1 + 0.01 * k), near);
    shrinking.next(1e-4 * (1 - 0.01 * k), near);
  }
  EXPECT_EQ(growing.side(), -1.0);   // it grew towards +z: turn
  EXPECT_EQ(shrinking.side(), 1.0);  // it shrank towards +z: keep
}

}  // namespace
}  // namespace usvs
