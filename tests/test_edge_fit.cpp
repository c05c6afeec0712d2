/** Tests of the edge fit (EdgeFit.h): the rank profile (eq. E_r) finds the edge of a blurred
 *  disc of exponential speckle whatever monotone grey map the image went through, where the erf
 *  profile on the grey levels (eq. E) lands on the dark side. */
#include <array>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "usvs/EdgeFit.h"
#include "usvs/FourierCurve.h"

namespace usvs {
namespace {

constexpr double kRadius = 30;  // [px]
const Eigen::Vector2d kCentre(128.3, 127.6);
constexpr int kHarmonics = 8, kSamples = 64;
constexpr double kBlur = 2;  // σ of the PSF's blur of the power, and σ_e of the fits [px]

/** The grey levels of a disc of radius kRadius about kCentre: mean power \p inside, 1 outside,
 *  blurred by a Gaussian of σ \p blur_px (the PSF mixing the two powers), attenuated by
 *  \p db_per_px [dB per px of depth v] with no TGC, times independent exponential speckle (seed
 *  \p seed), shown through a 60 dB log compression and a gamma 1.4 display (the generator of
 *  python_tests/test_independent_bmode.py draws the same map). */
cv::Mat1f greyDisc(double inside, double blur_px, int seed, double db_per_px = 0) {
  cv::Mat1f mean(256, 256);
  for (int v = 0; v < mean.rows; ++v)
    for (int u = 0; u < mean.cols; ++u)
      mean(v, u) = float((Eigen::Vector2d(u, v) - kCentre).norm() < kRadius ? inside : 1.0);
  cv::GaussianBlur(mean, mean, cv::Size(), blur_px, blur_px, cv::BORDER_REPLICATE);
  cv::RNG rng(seed);
  cv::Mat1f re(mean.size()), im(mean.size());
  rng.fill(re, cv::RNG::NORMAL, 0, 1);
  rng.fill(im, cv::RNG::NORMAL, 0, 1);
  cv::Mat1f grey(mean.size());
  for (int v = 0; v < mean.rows; ++v)
    for (int u = 0; u < mean.cols; ++u) {
      const double gain = std::pow(10.0, -db_per_px * (v - kCentre.y()) / 10);
      const double power = 0.5 * gain * mean(v, u) * (re(v, u) * re(v, u) + im(v, u) * im(v, u));
      const double level = std::clamp((10 * std::log10(power) + 45) / 60, 0.0, 1.0);
      grey(v, u) = float(std::round(255 * std::pow(level, 1 / 1.4)));
    }
  return grey;
}

/** The curve that the edge fit with \p profile and σ_e = kBlur gives on \p grey from the circle
 *  of radius kRadius + \p start_offset_px; the erf profile takes the means of the grey levels in
 *  bands 4–12 px on either side of the truth as c_in, c_out. */
FourierCurve fittedCurve(const cv::Mat1f& grey, EdgeProfile profile, double start_offset_px) {
  EdgeFitParameters p;
  p.profile = profile;
  p.iterations = 5;
  p.sigma_px = kBlur;
  FourierCurve curve(kHarmonics, kSamples);
  curve.initCircle(kCentre, kRadius + start_offset_px);
  cv::Mat1b in(grey.size(), uchar(0)), out(grey.size(), uchar(0));
  cv::circle(in, cv::Point(128, 128), int(kRadius - 4), cv::Scalar(255), cv::FILLED);
  cv::circle(in, cv::Point(128, 128), int(kRadius - 12), cv::Scalar(0), cv::FILLED);
  cv::circle(out, cv::Point(128, 128), int(kRadius + 12), cv::Scalar(255), cv::FILLED);
  cv::circle(out, cv::Point(128, 128), int(kRadius + 4), cv::Scalar(0), cv::FILLED);
  const Eigen::VectorXd c_in = Eigen::VectorXd::Constant(kSamples, cv::mean(grey, in)[0]);
  const Eigen::VectorXd c_out = Eigen::VectorXd::Constant(kSamples, cv::mean(grey, out)[0]);
  IntensityMaps maps;
  maps.linear.pixels = grey;
  grey.convertTo(maps.grey, CV_8U);
  EdgeFit(p, kHarmonics, kSamples).fit(maps, c_in, c_out, curve);
  return curve;
}

/** The mean radius [px] of fittedCurve(). */
double fittedRadius(const cv::Mat1f& grey, EdgeProfile profile, double start_offset_px) {
  return fittedCurve(grey, profile, start_offset_px).q()(0);
}

TEST(EdgeFit, TheRankProfileFindsTheEdgeWhateverTheGreyMapWhereTheGreyLevelsLandOnTheDarkSide) {
  // The true edge is where the blur mixes the two powers half and half: the circle of kRadius.
  // (With σ_e = 0.7 px against the blur's 2 px the rank fit lands 0.4–0.65 px on the dark side,
  // the erf fit 1.1–5 px: docs/real_images.md.)
  constexpr int kImages = 8;
  for (const auto& [inside, name] : {std::pair{std::pow(10.0, -1.5), "dark disc (-15 dB)"},
                                     std::pair{1e-6, "anechoic disc"}, std::pair{10.0, "bright disc (+10 dB)"}}) {
    for (const double start : {-1.5, 1.5}) {
      double rank = 0, erf = 0;
      for (int i = 0; i < kImages; ++i) {
        const cv::Mat1f grey = greyDisc(inside, kBlur, 10 * i + 1);
        rank += (fittedRadius(grey, EdgeProfile::rank, start) - kRadius) / kImages;
        erf += (fittedRadius(grey, EdgeProfile::erf, start) - kRadius) / kImages;
      }
      std::cout << name << ", from " << start << " px: mean radius error, rank " << rank
                << " px, erf on the grey levels " << erf << " px\n";
      EXPECT_LT(std::abs(rank), 0.1) << name << " from " << start << " px";
      // The grey levels' profile is the log's, steeper on the dark side: its fit lies there.
      const double dark_side = inside < 1 ? -1 : 1;
      EXPECT_GT(dark_side * erf, 1.0) << name << " from " << start << " px";
    }
  }
}

TEST(EdgeFit, TheRankProfileIsNotPulledInDepthByAttenuation) {
  // 0.06 dB per px with no TGC: 3.6 dB across the disc, so that a bright band's samples rank
  // lower at its bottom than at its top. Ranked pooled, the fitted curve would shift in depth
  // towards the dark side; with the depth trend of the grey levels removed, it stays put: the
  // mean over 8 images of the curve's shift in v (its sin ψ coefficient) within 0.1 px.
  constexpr int kImages = 8;
  for (const auto& [inside, name] :
       {std::pair{std::pow(10.0, -1.5), "dark disc (-15 dB)"}, std::pair{10.0, "bright disc (+10 dB)"}}) {
    double shift = 0, radius = 0;
    for (int i = 0; i < kImages; ++i) {
      const FourierCurve curve = fittedCurve(greyDisc(inside, kBlur, 10 * i + 3, 0.06), EdgeProfile::rank, 1.5);
      shift += (curve.centre().y() + curve.q()(kHarmonics + 1) - kCentre.y()) / kImages;
      radius += (curve.q()(0) - kRadius) / kImages;
    }
    std::cout << name << ": mean shift in depth " << shift << " px, mean radius error " << radius << " px\n";
    EXPECT_LT(std::abs(shift), 0.1) << name;
    EXPECT_LT(std::abs(radius), 0.1) << name;
  }
}

TEST(MidRankTable, GivesTheFractionBelowWithTiesCountedHalf) {
  const std::vector<int> sample = {3, 7, 7, 7, 200, 200, 255, 0, 3, 3, 767, 500};
  std::array<int, MidRankTable::kLevels> count{};
  for (const int g : sample) ++count[g];
  MidRankTable rank;
  rank.build(count);
  for (int g = 0; g < MidRankTable::kLevels; ++g) {
    double below = 0;
    for (const int x : sample) below += x < g ? 1.0 : x == g ? 0.5 : 0.0;
    EXPECT_DOUBLE_EQ(rank(g), below / double(sample.size())) << "level " << g;
  }
}

TEST(EdgeFit, TheRankProfileLeavesTheCurveAloneWithoutContrast) {
  const cv::Mat1f grey = greyDisc(1.0, kBlur, 7);  // the same power inside and out
  EXPECT_EQ(fittedRadius(grey, EdgeProfile::rank, 1.5), kRadius + 1.5);
}

}  // namespace
}  // namespace usvs
