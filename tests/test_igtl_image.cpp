// IgtlImage: the IMAGE matrix (centre-based, OpenIGTLink) against the probe frame of method.md
// (origin at the top centre of the image).
#include <gtest/gtest.h>

#include "usvs/IgtlImage.h"
#include "usvs/Pose.h"

using namespace usvs;

namespace {

/** The world position [m] of pixel (u, v) by the IMAGE convention: centre + (i − (W−1)/2)·s·î + (j − (H−1)/2)·s·ĵ. */
vpColVector igtlPixel(const vpHomogeneousMatrix& wMc, const ImageGeometry& g, double u, double v) {
  const double di = (u - 0.5 * (g.width - 1)) * g.pixel_m, dj = (v - 0.5 * (g.height - 1)) * g.pixel_m;
  vpColVector p(4);
  p[0] = di;
  p[1] = dj;
  p[2] = 0;
  p[3] = 1;
  return wMc * p;
}

/** The world position [m] of pixel (u, v) by method.md: wMp · ((u − u0)·s, v·s, 0). */
vpColVector probePixel(const vpHomogeneousMatrix& wMp, const ImageGeometry& g, double u, double v) {
  vpColVector p(4);
  p[0] = g.x(u);
  p[1] = g.y(v);
  p[2] = 0;
  p[3] = 1;
  return wMp * p;
}

}  // namespace

TEST(IgtlImage, TheImageCentreLiesHalfTheDepthBelowTheTopCentre) {
  ImageGeometry g;
  g.width = 200;
  g.height = 101;
  g.pixel_m = 0.3e-3;
  const vpHomogeneousMatrix tMc = topCentreMimageCentre(g);
  EXPECT_DOUBLE_EQ(tMc[0][3], 0.0);
  EXPECT_DOUBLE_EQ(tMc[1][3], 50 * 0.3e-3);
  EXPECT_DOUBLE_EQ(tMc[2][3], 0.0);
}

TEST(IgtlImage, EveryPixelLandsAtTheSameWorldPointByBothConventions) {
  ImageGeometry g;
  g.width = 256;
  g.height = 180;
  g.pixel_m = 0.2e-3;
  Pose pose;
  pose.t_m = {0.01, 0.02, -0.005};
  pose.thetau_rad = {0.1, -0.3, 0.25};
  const vpHomogeneousMatrix wMp = pose.matrix();
  const vpHomogeneousMatrix wMc = imageMatrixOfProbe(wMp, g, vpHomogeneousMatrix());
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, {255.0, 0.0}, {127.5, 0.0}, {0.0, 179.0}, {40.0, 90.0}}) {
    const vpColVector a = igtlPixel(wMc, g, u, v), b = probePixel(wMp, g, u, v);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-12) << u << "," << v;
  }
  const vpHomogeneousMatrix back = probePoseOfImage(wMc, g, vpHomogeneousMatrix());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(back[r][c], wMp[r][c], 1e-12);
}

TEST(IgtlImage, TheCalibrationMovesTheProbeFrameOffTheImage) {
  ImageGeometry g;
  Pose cal;  // the probe frame 5 mm above the image's top centre, turned 10° about its y axis
  cal.t_m = {0, -5e-3, 0};
  cal.thetau_rad = {0, 10 * M_PI / 180, 0};
  const vpHomogeneousMatrix wMc(0.01, 0.02, 0.03, 0.2, 0.1, -0.1);
  const vpHomogeneousMatrix wMp = probePoseOfImage(wMc, g, cal.matrix());
  const vpHomogeneousMatrix wMt = probePoseOfImage(wMc, g, vpHomogeneousMatrix());
  const vpHomogeneousMatrix tMp = wMt.inverse() * wMp;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(tMp[r][c], cal.matrix()[r][c], 1e-12);
  const vpHomogeneousMatrix again = imageMatrixOfProbe(wMp, g, cal.matrix());
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(again[r][c], wMc[r][c], 1e-12);
}
