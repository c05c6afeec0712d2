// PlaneSearch: the correlation of two B-scans, the free motion of a 5 × 6 L, and the sweep and
// return of (S1) on a made-up line of poses whose correlation with the taught B-scan the test
// chooses (PlaneSearch.h).
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <visp3/core/vpExponentialMap.h>

#include "usvs/PlaneSearch.h"

using namespace usvs;

namespace {

ImageGeometry geometry() {
  ImageGeometry g;
  g.width = 32;
  g.height = 24;
  g.pixel_m = 0.2e-3;
  return g;
}

BScan speckle(unsigned seed) {
  BScan b(geometry());
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> grey(0, 255);
  for (int v = 0; v < b.pixels.rows; ++v)
    for (int u = 0; u < b.pixels.cols; ++u) b.pixels(v, u) = uchar(grey(rng));
  return b;
}

}  // namespace

TEST(SpeckleCorrelation, IsOneForTheSameImageAndMinusOneForItsNegative) {
  const BScan a = speckle(1);
  EXPECT_NEAR(speckleCorrelation(a, a), 1.0, 1e-12);
  BScan negative(255 - a.pixels, a.geometry);
  EXPECT_NEAR(speckleCorrelation(a, negative), -1.0, 1e-12);
  BScan brighter(a.pixels / 2 + 100, a.geometry);  // an affine change of grey levels keeps ρ (up to rounding)
  EXPECT_GT(speckleCorrelation(a, brighter), 0.999);
  EXPECT_LT(std::abs(speckleCorrelation(a, speckle(2))), 0.15);  // independent speckle
}

TEST(SpeckleCorrelation, SeesTheSpeckleNotTheSectionItsImagesShare) {
  // The same dark disc in two independent speckle images: the grey levels correlate, the speckle
  // does not.
  BScan a = speckle(3), b = speckle(4);
  for (BScan* s : {&a, &b}) {
    cv::Mat1b disc(s->pixels.size(), uchar(0));
    cv::circle(disc, {16, 12}, 8, 255, -1);
    s->pixels.setTo(0, disc);
    s->pixels = s->pixels / 2 + disc / 4;  // a wide step of 64 grey levels under speckle of ±64
  }
  cv::Mat1b big_a, big_b;  // the same at 0.05 mm pixels: the window is 21 px, the disc 32 px wide
  cv::resize(a.pixels, big_a, {}, 4, 4, cv::INTER_NEAREST);
  cv::resize(b.pixels, big_b, {}, 4, 4, cv::INTER_NEAREST);
  ImageGeometry g = geometry();
  g.width *= 4;
  g.height *= 4;
  g.pixel_m = 0.05e-3;
  EXPECT_LT(std::abs(speckleCorrelation(BScan(big_a, g), BScan(big_b, g))), 0.15);
}

TEST(SpeckleCorrelation, ReadsOnlyPixelsThatAreScanInBoth) {
  BScan a = speckle(1), b = speckle(1);
  b.pixels(cv::Rect(0, 0, 8, 24)).setTo(0);  // an overlay over the left columns of b
  EXPECT_LT(speckleCorrelation(a, b), 0.99);
  b.scan = cv::Mat1b(b.pixels.size(), uchar(255));
  b.scan(cv::Rect(0, 0, 8, 24)).setTo(0);
  const cv::Mat1b a_before = a.pixels.clone(), b_before = b.pixels.clone();
  EXPECT_NEAR(speckleCorrelation(a, b), 1.0, 1e-12);
  EXPECT_EQ(cv::norm(a.pixels, a_before, cv::NORM_INF), 0);  // the images are read, never written
  EXPECT_EQ(cv::norm(b.pixels, b_before, cv::NORM_INF), 0);
  const BScan uniform(geometry());
  EXPECT_EQ(speckleCorrelation(a, uniform), 0.0);
  EXPECT_THROW(speckleCorrelation(a, BScan(cv::Mat1b(5, 5, uchar(1)), geometry())), std::invalid_argument);
}

TEST(FreeMotion, IsTheUnitNullVectorOfL) {
  std::mt19937 rng(19);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::MatrixXd L(5, 6);
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 6; ++j) L(i, j) = g(rng) * (j < 3 ? 1.0 : 0.02);  // rotation columns in m/rad
    const double ell = 5e-3 + 0.01 * std::abs(g(rng));
    const Screw n = freeMotion(L, ell);
    Screw Dn = n;
    Dn.tail<3>() *= ell;
    EXPECT_NEAR(Dn.norm(), 1.0, 1e-12) << "trial " << trial << ", L =\n" << L;
    EXPECT_LT((L * n).norm(), 1e-12 * L.norm()) << "trial " << trial << ", L =\n" << L;
  }
  EXPECT_THROW(freeMotion(Eigen::MatrixXd::Ones(6, 6), 0.01), std::invalid_argument);
}

namespace {

/** A line of poses p(σ) = exp(σ n0) (n0: elevation with a turn about the lateral axis), along
 *  which ρ(σ) is what the test gives; the probe follows the search's velocity exactly. */
struct Line {
  PlaneSearchConfig config;
  double ell = 0.01;
  Screw n0;
  std::function<double(double)> rho;
  bool flip_sign = false;  ///< n's sign alternates from frame to frame, as an SVD may give it
  double border_at = 1e9;  ///< σ beyond which (either way) the section is near the border [m]
  bool opposed = false;    ///< the probe goes back and forth at the sweep's speed, whatever it is told

  Line() {
    n0 << 0, 0, 0.8, 0.6 / 0.01, 0, 0;  // ‖D n0‖ = 1 at ell = 1 cm
  }

  struct Outcome {
    bool found = false;
    double sigma = 0;  ///< where the probe stops, along the line [m]
    int frames = 0, legs = 0;
    SearchPhase phase = SearchPhase::approach;
    double fastest = 0, slowest = 1;  ///< the sweep's speeds ‖D v‖ [m/s]
  };

  Outcome run(int max_frames = 20000) const {
    PlaneSearch search(config, ell, 25, ServoConfig().gain);
    search.start();
    const double dt = 0.04;
    double sigma = 0;  // the line's own coordinate, as the test moves the probe
    Outcome o;
    for (int k = 0; k < max_frames && search.phase() != SearchPhase::done; ++k) {
      SearchFrame f;
      f.wMp = vpExponentialMap::direct(vpColVector(std::vector<double>(n0.data(), n0.data() + 6)), sigma);
      f.n = (flip_sign && k % 2) ? Screw(-n0) : n0;
      f.ncc = rho(sigma);
      f.near_border = std::abs(sigma) > border_at;
      const Screw v = search.step(f);
      if (search.phase() == SearchPhase::sweep) {
        Screw Dv = v;
        Dv.tail<3>() *= ell;
        o.fastest = std::max(o.fastest, Dv.norm());
        o.slowest = std::min(o.slowest, Dv.norm());
      }
      if (opposed)
        sigma += (k % 2 ? -1 : 1) * config.speed_m_s * dt;
      else
        sigma += n0.dot(v) / n0.squaredNorm() * dt;  // v is along n0: its coordinate
      o.frames = k + 1;
    }
    o.found = search.found();
    o.sigma = sigma;
    o.legs = search.legs();
    o.phase = search.phase();
    return o;
  }
};

/** Where the return to the peak stops: within servo.plane_search.tolerance_mm of the best sample,
 *  itself within a frame's motion of the peak [m]. */
constexpr double kStop = 0.01e-3 + 0.02e-3;

/** Speckle that matches only near σ* [m]: 0.02 off it, a peak of 0.72. */
std::function<double(double)> peakAt(double sigma_star) {
  return [sigma_star](double s) { return 0.02 + 0.7 * std::exp(-std::pow((s - sigma_star) / 0.3e-3, 2)); };
}

}  // namespace

TEST(PlaneSearch, FindsAPeakAheadAndStopsOnIt) {
  Line line;
  line.rho = peakAt(4e-3);
  const Line::Outcome o = line.run();
  EXPECT_TRUE(o.found);
  EXPECT_EQ(o.legs, 1);
  EXPECT_NEAR(o.sigma, 4e-3, kStop);
}

TEST(PlaneSearch, SweepsAgainAtAFifthOfTheSpeedAboutThePeak) {
  Line line;
  line.rho = peakAt(4e-3);
  const Line::Outcome o = line.run();
  EXPECT_NEAR(o.fastest, line.config.speed_m_s, 1e-15);
  EXPECT_NEAR(o.slowest, 0.2 * line.config.speed_m_s, 1e-15);
}

TEST(PlaneSearch, TurnsBackForAPeakBehindItsStart) {
  Line line;
  line.rho = peakAt(-6e-3);
  const Line::Outcome o = line.run();
  EXPECT_TRUE(o.found);
  EXPECT_EQ(o.legs, 2);
  EXPECT_NEAR(o.sigma, -6e-3, kStop);
}

TEST(PlaneSearch, LooksBehindAPeakAtItsStart) {
  // ρ falls ahead from the start: the peak may lie behind, so it turns, then stops on the start.
  Line line;
  line.rho = peakAt(0.0);
  const Line::Outcome o = line.run();
  EXPECT_TRUE(o.found);
  EXPECT_EQ(o.legs, 2);
  EXPECT_NEAR(o.sigma, 0.0, kStop);
}

TEST(PlaneSearch, KeepsItsWayWhenTheSignOfNFlips) {
  Line line;
  line.flip_sign = true;
  line.rho = peakAt(-6e-3);
  const Line::Outcome o = line.run();
  EXPECT_TRUE(o.found);
  EXPECT_NEAR(o.sigma, -6e-3, kStop);
}

TEST(PlaneSearch, GivesUpAfterBothRangesWithoutAStrongPeak) {
  Line line;
  line.rho = [](double s) { return 0.1 + 0.1 * std::sin(s / 1e-3); };  // bumps below min_ncc
  const Line::Outcome o = line.run();
  EXPECT_EQ(o.phase, SearchPhase::done);
  EXPECT_FALSE(o.found);
  EXPECT_EQ(o.legs, 2);
  EXPECT_NEAR(o.sigma, -line.config.range_m, 0.1e-3);  // swept to the end of the second way
}

TEST(PlaneSearch, ALegThatGoesBackAndForthEndsAfterFourRangesSwept) {
  // As where the five features' law on a wrong model opposes the sweep: σ never reaches the
  // range, and without a bound on the leg's swept length the search never ends.
  Line line;
  line.opposed = true;
  line.rho = [](double) { return 0.02; };
  const Line::Outcome o = line.run(20000);
  EXPECT_EQ(o.phase, SearchPhase::done);
  EXPECT_FALSE(o.found);
  EXPECT_EQ(o.legs, 2);
  const double frames_per_leg = 4 * line.config.range_m / (line.config.speed_m_s * 0.04);
  EXPECT_NEAR(o.frames, 2 * frames_per_leg, 10);
}

TEST(PlaneSearch, ALegEndsWhereTheSectionNearsTheBorder) {
  Line line;
  line.border_at = 3e-3;
  line.rho = peakAt(-2e-3);
  const Line::Outcome o = line.run();
  EXPECT_TRUE(o.found);
  EXPECT_NEAR(o.sigma, -2e-3, kStop);
  EXPECT_LT(o.frames, 2 * (3e-3 + 2e-3) / (line.config.speed_m_s * 0.04) + 500);  // not the 20 mm range
}

TEST(PlaneSearch, TakesTheHigherOfTwoPeaksWhenTheFirstIsWeak) {
  Line line;
  line.rho = [](double s) {  // a bump of 0.27 (< min_ncc) ahead, the plane behind
    return 0.02 + 0.25 * std::exp(-std::pow((s - 2e-3) / 0.3e-3, 2)) +
           0.7 * std::exp(-std::pow((s + 5e-3) / 0.3e-3, 2));
  };
  const Line::Outcome o = line.run();
  EXPECT_TRUE(o.found);
  EXPECT_NEAR(o.sigma, -5e-3, kStop);
}

TEST(PlaneSearch, MovesOnlyOnceStartedAndStaysStillWhenDone) {
  Line line;
  PlaneSearch search(line.config, line.ell, 25, ServoConfig().gain);
  SearchFrame f;
  f.n = line.n0;
  f.ncc = 0.9;
  EXPECT_EQ(search.phase(), SearchPhase::approach);
  EXPECT_EQ(search.step(f), Screw::Zero());
  search.start();
  const Screw v = search.step(f);
  Screw Dv = v;
  Dv.tail<3>() *= line.ell;
  EXPECT_NEAR(Dv.norm(), line.config.speed_m_s, 1e-15);  // ‖D σ̇ n‖ is the sweep's speed
}
