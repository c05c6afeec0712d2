// Preprocessor: the maps of a region equal those of the whole frame there; the coarse grid of
// a wide smoothing keeps the blur and the half-way level of an edge, and its block means are
// those of P in the scan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

#include "usvs/Preprocessing.h"

using namespace usvs;

namespace {

/** A \p width × \p height B-scan of uniform random grey levels (seed \p seed), and with
 *  \p sector a scan region: the pixels below the line v = u/2 (a fan's edge). */
BScan randomScan(int width, int height, std::uint64_t seed, bool sector) {
  ImageGeometry g;
  g.width = width;
  g.height = height;
  BScan image(g);
  cv::RNG rng(seed);
  rng.fill(image.pixels, cv::RNG::UNIFORM, 0, 256);
  if (sector) {
    image.scan = cv::Mat1b(height, width, uchar(0));
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) image.scan(v, u) = 2 * v >= u ? 255 : 0;
  }
  return image;
}

}  // namespace

TEST(Preprocessor, TheMapsOfARegionAreThoseOfTheWholeFrameOnIt) {
  // Smoothing 2 px (one node per pixel) and 9 px (nodes every 4 px), with and without a scan
  // region, regions inside the frame and cut by its border.
  for (const double sigma : {2.0, 9.0})
    for (const bool sector : {false, true}) {
      ContourParameters config;
      config.smoothing_px = sigma;
      const BScan image = randomScan(301, 257, 11, sector);
      Preprocessor whole_pre(config), region_pre(config);
      const IntensityMaps& whole = whole_pre.intensity(image);
      EXPECT_TRUE(whole.region.empty());
      for (const cv::Rect roi : {cv::Rect(60, 40, 90, 70), cv::Rect(-20, 200, 120, 90), cv::Rect(250, 3, 80, 51)}) {
        const IntensityMaps& part = region_pre.intensity(image, roi);
        const cv::Rect inside = roi & cv::Rect(0, 0, image.geometry.width, image.geometry.height);
        EXPECT_EQ(part.region, inside);
        EXPECT_TRUE(part.covers(inside));
        if (inside.x > 0) EXPECT_FALSE(part.covers(cv::Rect(inside.x - 1, inside.y, inside.width, inside.height)));
        // Bilinear reads of J between the region's pixels read only theirs.
        for (int v = inside.y; v < inside.br().y - 1; ++v)
          for (int u = inside.x; u < inside.br().x - 1; ++u) {
            ASSERT_EQ(part.linear.pixels(v, u), whole.linear.pixels(v, u)) << "σ " << sigma << " at " << u << ", " << v;
            ASSERT_EQ(part.smoothed.at(u + 0.25, v + 0.5), whole.smoothed.at(u + 0.25, v + 0.5))
                << "σ " << sigma << ", sector " << sector << ", region " << roi << " at " << u << ", " << v;
          }
      }
    }
}

TEST(Preprocessor, TheCoarseGridOfAWideSmoothingIsTheGaussianOfThePixels) {
  // σ = 8 px: nodes every 4 px. Against the Gaussian of σ 8 px of the pixels themselves, on a
  // vertical step edge at u = 500.3 (a pixel partly on each side): J within 1 % of the step
  // everywhere (the bilinear reading between nodes errs by up to k²|J''|/8), and its half-way
  // level on the edge within 0.05 px (J'' = 0 there, and small within a node of it).
  ContourParameters config;
  config.smoothing_px = 8;
  config.intensity = IntensityKind::log;
  ImageGeometry g;
  g.width = 1024;
  g.height = 96;
  BScan image(g);
  const double edge = 500.3;
  for (int u = 0; u < g.width; ++u) {
    const double bright = std::clamp(u + 0.5 - edge, 0.0, 1.0);
    image.pixels.col(u).setTo(cv::Scalar(cvRound(20 + 200 * bright)));
  }
  Preprocessor pre(config);
  EXPECT_EQ(pre.gridStep(), 4);
  const IntensityMaps& maps = pre.intensity(image);
  cv::Mat1f P, exact;
  image.pixels.convertTo(P, CV_32F);
  cv::GaussianBlur(P, exact, cv::Size(), 8, 8, cv::BORDER_REPLICATE);
  double worst = 0;
  const int v = 48;
  for (double u = 40; u < g.width - 40; u += 0.37) {
    const int u0 = int(u);
    const double e = (1 - (u - u0)) * exact(v, u0) + (u - u0) * exact(v, u0 + 1);
    worst = std::max(worst, std::abs(maps.smoothed.at(u, v) - e));
  }
  EXPECT_LT(worst, 0.01 * 200);
  const double half = 120;  // half-way between 20 and 220
  double lo = edge - 10, hi = edge + 10;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (maps.smoothed.at(mid, v) < half ? lo : hi) = mid;
  }
  EXPECT_NEAR(lo, edge, 0.05);
}

TEST(Preprocessor, TheBlockMeansOfAWideSmoothingAreThoseOfPInTheScan) {
  // σ = 9 px (nodes every 4 px) with a fan's edge, on a frame whose size is no multiple of 4,
  // power intensity: P = LUT(g) in the scan, 0 outside, on every pixel; J on the nodes is
  // G∗(block means of P) / G∗(block means of M) in the scan, against OpenCV's own area resize
  // and Gaussian.
  ContourParameters config;
  config.smoothing_px = 9;
  const BScan image = randomScan(301, 257, 5, true);
  Preprocessor pre(config);
  const int k = pre.gridStep();
  ASSERT_EQ(k, 4);
  const IntensityMaps& maps = pre.intensity(image);

  cv::Mat1f lut(1, 256), P, M;
  for (int g = 0; g < 256; ++g) lut(0, g) = float(std::pow(10.0, config.dynamic_range_db * (g / 255.0 - 1.0) / 10));
  cv::LUT(image.pixels, lut, P);
  P.setTo(0, image.scan == 0);
  image.scan.convertTo(M, CV_32F, 1.0 / 255);
  for (int v = 0; v < P.rows; ++v)
    for (int u = 0; u < P.cols; ++u) ASSERT_EQ(maps.linear.pixels(v, u), P(v, u)) << "P at " << u << ", " << v;

  const cv::Size grid(P.cols / k, P.rows / k);
  const cv::Rect blocks(0, 0, grid.width * k, grid.height * k);
  cv::Mat1f P_means, M_means, GP, GM;
  cv::resize(P(blocks), P_means, grid, 0, 0, cv::INTER_AREA);
  cv::resize(M(blocks), M_means, grid, 0, 0, cv::INTER_AREA);
  const double sigma_k = std::sqrt(9.0 * 9.0 - k * k / 12.0) / k;
  const cv::Size kernel(pre.kernelTaps(), pre.kernelTaps());
  cv::GaussianBlur(P_means, GP, kernel, sigma_k, sigma_k, cv::BORDER_REPLICATE);
  cv::GaussianBlur(M_means, GM, kernel, sigma_k, sigma_k, cv::BORDER_REPLICATE);
  ASSERT_EQ(maps.smoothed.pixels.size(), grid);
  for (int j = 0; j < grid.height; ++j)
    for (int i = 0; i < grid.width; ++i) {
      const float expected = M_means(j, i) > 0 ? GP(j, i) / std::max(GM(j, i), 1e-6f) : 0.f;
      ASSERT_NEAR(maps.smoothed.pixels(j, i), expected, 1e-5 * std::abs(expected) + 1e-12)
          << "J at node " << i << ", " << j;
    }
}
