// Pixel ↔ probe ↔ world geometry, poses, and slicing of an analytic volume.
#include <gtest/gtest.h>

#include <random>

#include <visp3/core/vpExponentialMap.h>

#include "usvs/Error.h"
#include "usvs/Pose.h"
#include "usvs/Slicer.h"

using namespace usvs;

TEST(ImageGeometry, PixelToProbeFollowsTheContract) {
  ImageGeometry g;  // 256 × 256, 0.2 mm
  EXPECT_DOUBLE_EQ(g.u0(), 127.5);
  EXPECT_DOUBLE_EQ(g.x(127.5), 0.0);
  EXPECT_DOUBLE_EQ(g.x(0), -127.5 * 0.2e-3);
  EXPECT_DOUBLE_EQ(g.y(0), 0.0);
  EXPECT_DOUBLE_EQ(g.y(100), 20e-3);
  const Eigen::Vector2d uv(17.25, 203.5);
  EXPECT_LT((g.toPixel(g.toProbe(uv)) - uv).norm(), 1e-12);
}

TEST(Pose, ParsesMillimetresAndDegrees) {
  const Pose p = parsePose("1,2,3,90,0,0", "--pose");
  EXPECT_NEAR(p.t_m.y(), 2e-3, 1e-15);
  EXPECT_NEAR(p.thetau_rad.x(), M_PI / 2, 1e-15);
  // A 90° rotation about x maps the probe's y (depth) onto the world's z.
  const Eigen::Vector3d wP = transformPoint(p.matrix(), {0, 1e-3, 0});
  EXPECT_NEAR(wP.z(), 3e-3 + 1e-3, 1e-12);
  EXPECT_NEAR(wP.y(), 2e-3, 1e-12);
}

TEST(Pose, RejectsMalformedText) {
  for (const char* bad : {"1,2,3", "1,2,3,4,5,x", "1,2,3,4,5,6,7", "nan,0,0,0,0,0", "", "1,,2,3,4,5"})
    EXPECT_THROW(parsePose(bad, "--pose"), InputError) << bad;
}

TEST(Pose, MatrixRoundTrip) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int n = 0; n < 20; ++n) {
    Pose p;
    p.t_m = {U(rng), U(rng), U(rng)};
    p.thetau_rad = Eigen::Vector3d(U(rng), U(rng), U(rng)) * 1.5;
    const Pose q = Pose::fromMatrix(p.matrix());
    EXPECT_LT((q.t_m - p.t_m).norm(), 1e-12);
    EXPECT_LT((q.thetau_rad - p.thetau_rad).norm(), 1e-9);
  }
}

TEST(Pose, ScrewsKeepViSPsOrderOfTheVelocityTwist) {
  // ViSP's twist is (v, ω): the exponential map of a pure vx is a translation along x.
  const Screw v = (Screw() << 0.01, 0, 0, 0, 0, 0).finished();
  const vpHomogeneousMatrix M = vpExponentialMap::direct(toColVector(v), 1.0);
  EXPECT_NEAR(M[0][3], 0.01, 1e-15);
  const Screw w = (Screw() << 1, -2, 3, -0.4, 0.5, -0.6).finished();
  EXPECT_EQ(toScrew(toColVector(w)), w);
  EXPECT_EQ(toColVector(w).size(), 6u);
}

namespace {

/** A volume holding the linear ramp V(i, j, k) = 10 + i + 2 j + k: trilinear interpolation
 *  reproduces it exactly, up to the rounding to 8 bits and the slicer's 1/4096-voxel
 *  fixed-point weights. */
Volume rampVolume() {
  VolumeGeometry g;
  g.size = {60, 60, 50};
  g.spacing_m = {0.5e-3, 0.4e-3, 0.6e-3};
  g.origin_m = {-15e-3, -1e-3, -15e-3};
  Volume v(g);
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) v.at(i, j, k) = static_cast<std::uint8_t>(10 + i + 2 * j + k);
  return v;
}

double ramp(const VolumeGeometry& g, const Eigen::Vector3d& wP) {
  const Eigen::Vector3d q = g.toVoxel(wP);
  return 10 + q.x() + 2 * q.y() + q.z();
}

}  // namespace

TEST(Slicer, LinearRampComesBackExactly) {
  const Volume volume = rampVolume();
  const VolumeGeometry& g = volume.geometry();
  ImageGeometry image{64, 48, 0.3e-3};
  Slicer slicer(volume, image, 0.0, 1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  int inside = 0, outside = 0;
  for (int n = 0; n < 25; ++n) {
    const Pose pose{Eigen::Vector3d(U(rng) * 5e-3, U(rng) * 3e-3, U(rng) * 5e-3),
                    Eigen::Vector3d(U(rng), U(rng), U(rng)) * 0.6};
    const vpHomogeneousMatrix wMp = pose.matrix();
    BScan b(image);
    slicer.slice(wMp, b);
    for (int v = 0; v < image.height; ++v)
      for (int u = 0; u < image.width; ++u) {
        const Eigen::Vector3d wP = transformPoint(wMp, {image.x(u), image.y(v), 0});
        const Eigen::Vector3d q = g.toVoxel(wP);
        // The slicer keeps 0.01 voxel inside the grid for its fixed-point arithmetic.
        const bool in = (q.array() >= 0.01).all() && (q.array() <= (g.size.cast<double>().array() - 1.01)).all();
        if (in) {
          ++inside;
          EXPECT_NEAR(volume.sample(wP), ramp(g, wP), 2e-4) << "pose " << pose.t_m.transpose();
          ASSERT_NEAR(b.pixels(v, u), ramp(g, wP), 0.5 + 0.01) << "pixel " << u << "," << v;
        } else if ((q.array() < -0.01).any() || (q.array() > g.size.cast<double>().array() - 0.99).any()) {
          ++outside;
          ASSERT_EQ(b.pixels(v, u), 0) << "outside the volume must be black, pixel " << u << "," << v;
        }
      }
  }
  EXPECT_GT(inside, 10000);
  EXPECT_GT(outside, 1000);
}

TEST(Slicer, IdentityPoseReadsTheVolumePlane) {
  // Probe at the world origin: pixel (u, v) is the world point (x(u), y(v), 0).
  const Volume volume = rampVolume();
  ImageGeometry image{32, 32, 0.5e-3};
  Slicer slicer(volume, image, 0.0, 1);
  BScan b(image);
  slicer.slice(vpHomogeneousMatrix(), b);
  const double expected = ramp(volume.geometry(), {image.x(20), image.y(10), 0});
  EXPECT_NEAR(b.pixels(10, 20), expected, 0.5 + 1e-9);
}

TEST(Slicer, SteepVoxelStepsInterpolateWithoutOverflow) {
  // A checkerboard of 0 and 255: neighbouring corners differ by the full range, the worst
  // case of the fixed-point blends; compare with the float trilinear interpolation.
  VolumeGeometry g;
  g.size = {40, 40, 40};
  g.spacing_m = {0.3e-3, 0.3e-3, 0.3e-3};
  g.origin_m = {-6e-3, -1e-3, -6e-3};
  Volume volume(g);
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) volume.at(i, j, k) = ((i + j + k) % 2) ? 255 : 0;
  const ImageGeometry image{40, 30, 0.17e-3};
  Slicer slicer(volume, image, 0.0, 1);
  const vpHomogeneousMatrix wMp(0.3e-3, 0.2e-3, 0.1e-3, 0.3, -0.2, 0.4);
  BScan b(image);
  slicer.slice(wMp, b);
  int compared = 0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const Eigen::Vector3d wP = transformPoint(wMp, {image.x(u), image.y(v), 0});
      const Eigen::Vector3d q = g.toVoxel(wP);
      if ((q.array() < 0.01).any() || (q.array() > 38.99).any()) continue;
      ASSERT_NEAR(b.pixels(v, u), volume.sample(wP), 0.5 + 0.2) << "pixel " << u << "," << v;
      ++compared;
    }
  EXPECT_GT(compared, 500);
}

TEST(Slicer, PlanesMissingTheVolumeAreBlack) {
  // Rows entirely beside the volume, planes far away, planes parallel to a face outside it.
  const Volume volume = rampVolume();
  ImageGeometry image{64, 48, 0.3e-3};
  Slicer slicer(volume, image, 3.0, 1);
  for (const vpHomogeneousMatrix& wMp :
       {vpHomogeneousMatrix(0, 0, 0.5, 0, 0, 0), vpHomogeneousMatrix(1.0, 0, 0, 0, 0, 0),
        vpHomogeneousMatrix(0, 0, 30e-3, 0.3, 0.2, 0.1), vpHomogeneousMatrix(-30e-3, 0, 0, 0, 1.5707963, 0),
        vpHomogeneousMatrix(0, -40e-3, 0, 1.5707963, 0, 0)}) {
    const BScan b = slicer.acquire(wMp);
    EXPECT_EQ(cv::countNonZero(b.pixels), 0) << wMp;
  }
}

TEST(Slicer, ConsecutiveFramesOfAStillProbeDiffer) {
  const Volume volume = rampVolume();
  ImageGeometry image{40, 40, 0.3e-3};
  Slicer noisy(volume, image, 3.0, 9);
  const vpHomogeneousMatrix wMp(0, 2e-3, 0, 0, 0, 0);
  const BScan a = noisy.acquire(wMp), b = noisy.acquire(wMp);
  EXPECT_GT(cv::norm(a.pixels, b.pixels, cv::NORM_L1), 40 * 40);
  BScan clean(image);
  noisy.slice(wMp, clean);
  // The noise has the configured std, on average zero.
  cv::Mat diff;
  cv::subtract(a.pixels, clean.pixels, diff, cv::noArray(), CV_32F);
  cv::Scalar mean, std;
  cv::meanStdDev(diff, mean, std);
  EXPECT_NEAR(mean[0], 0.0, 0.3);
  EXPECT_NEAR(std[0], 3.0, 0.4);
}
