// SequenceReplay: the frames of a tracked sequence with valid transforms, in order, each with its
// probe pose (method.md's frame: origin at the top centre of the image) and time stamp.
#include <gtest/gtest.h>

#include <cmath>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "input_error.h"
#include "usvs/Error.h"
#include "usvs/Pose.h"
#include "usvs/SequenceReplay.h"

using namespace usvs;
using usvs::test::errorOf;

namespace {

constexpr double kPixelMm = 0.3;
constexpr int kWidth = 20, kHeight = 12;

/** A probe pose per frame: along z, turning about x and y. */
vpHomogeneousMatrix poseOf(int n) { return vpHomogeneousMatrix(0.01 + 1e-3 * n, 0.02, 0.03 * n, 0.1 * n, -0.2, 0.3); }

/** rMi [mm] of a B-scan taken at probe pose \p wMp: pixel (u, v) at x = (u − u0)·s, y = v·s. */
Eigen::Matrix4d imageToReference(const vpHomogeneousMatrix& wMp, double pixel_mm) {
  const Eigen::Matrix3d R = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d t_mm = 1e3 * toEigen(wMp.getTranslationVector());
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = R.col(0) * pixel_mm;
  m.block<3, 1>(0, 1) = R.col(1) * pixel_mm;
  m.block<3, 1>(0, 2) = R.col(2);
  m.block<3, 1>(0, 3) = t_mm - R.col(0) * 0.5 * (kWidth - 1) * pixel_mm;
  return m;
}

/** \p frames frames, frame n filled with grey 10 + n, invalid where \p valid says so. */
TrackedSequence sequence(const std::vector<bool>& valid, bool timestamps = true) {
  TrackedSequence s;
  s.width = kWidth;
  s.height = kHeight;
  for (std::size_t n = 0; n < valid.size(); ++n) {
    s.pixels.insert(s.pixels.end(), std::size_t(kWidth) * kHeight, std::uint8_t(10 + n));
    TrackedFrame f;
    f.rMi = imageToReference(poseOf(int(n)), kPixelMm);
    f.valid = valid[n];
    f.timestamp_s = timestamps ? 100.0 + 0.05 * double(n) : 0.0;
    s.frames.push_back(f);
  }
  return s;
}

}  // namespace

TEST(SequenceReplay, HandsOutTheValidFramesInOrderThenEnds) {
  SequenceReplay replay(sequence({true, false, true, false, true}), "sweep.seq.mha", 0.1);
  EXPECT_EQ(replay.geometry(), (ImageGeometry{kWidth, kHeight, kPixelMm * 1e-3}));
  EXPECT_EQ(replay.validFrames(), 3u);
  Frame f;
  for (const int n : {0, 2, 4}) {
    EXPECT_EQ(replay.endStatus(), RunStatus::running);
    ASSERT_TRUE(replay.next(f));
    EXPECT_EQ(f.image.pixels(5, 7), 10 + n);
    EXPECT_EQ(f.image.geometry, replay.geometry());
    EXPECT_DOUBLE_EQ(f.time_s, 100.0 + 0.05 * n);
    EXPECT_DOUBLE_EQ(replay.now_s(), f.time_s);
    EXPECT_DOUBLE_EQ(f.received_s, f.time_s);
    EXPECT_FALSE(f.always_new);
    const vpHomogeneousMatrix e = poseOf(n).inverse() * f.wMp;
    EXPECT_LT(e.getTranslationVector().frobeniusNorm(), 1e-12) << "frame " << n;
    EXPECT_LT(vpColVector(vpThetaUVector(e.getRotationMatrix())).frobeniusNorm(), 1e-12) << "frame " << n;
  }
  EXPECT_FALSE(replay.next(f));
  EXPECT_EQ(replay.endStatus(), RunStatus::end_of_sequence);
  EXPECT_EQ(replay.skippedFrames(), 2u);
  EXPECT_NE(replay.endMessage().find("3 of its 5 frames"), std::string::npos) << replay.endMessage();
  replay.rewind();
  EXPECT_EQ(replay.endStatus(), RunStatus::running);
  ASSERT_TRUE(replay.next(f));
  EXPECT_EQ(f.image.pixels(0, 0), 10);
}

TEST(SequenceReplay, EveryPixelLandsWhereTheImageToReferenceTransformPutsIt) {
  // The closed form of SequenceReplay.h: wMp · (x, y, 0) = 1e-3 · rMi · (u, v, 0, 1) for the
  // probe-plane point (x, y) = ((u − u0)·s, v·s) of pixel (u, v), for any rMi with square
  // pixels on orthogonal axes, here with a third column that is not a unit normal.
  Eigen::Matrix4d rMi = imageToReference(vpHomogeneousMatrix(-0.1, 0.2, 0.05, 1.0, 0.5, -2.0), 0.45);
  rMi.block<3, 1>(0, 2) *= 0.7;
  const vpHomogeneousMatrix wMp = probePoseOfImageToReference(rMi, kWidth);
  const ImageGeometry g{kWidth, kHeight, 0.45e-3};
  for (const auto& [u, v] : {std::pair{0.0, 0.0}, {19.0, 0.0}, {9.5, 11.0}, {3.25, 7.5}}) {
    const Eigen::Vector2d xy = g.toProbe({u, v});
    const vpColVector p = wMp * vpColVector({xy.x(), xy.y(), 0.0, 1.0});
    const Eigen::Vector4d r = 1e-3 * rMi * Eigen::Vector4d(u, v, 0, 1);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p[i], r(i), 1e-15) << "pixel (" << u << ", " << v << ")";
  }
  EXPECT_TRUE(wMp.isAnHomogeneousMatrix());
}

TEST(SequenceReplay, TimesFramesByTheirIndexWhenTheSequenceHasNoTimeStamps) {
  SequenceReplay replay(sequence({false, true, true}, false), "sweep.seq.mha", 0.04);
  Frame f;
  ASSERT_TRUE(replay.next(f));
  EXPECT_DOUBLE_EQ(f.time_s, 0.04);
  ASSERT_TRUE(replay.next(f));
  EXPECT_DOUBLE_EQ(f.time_s, 0.08);
}

TEST(SequenceReplay, RefusesSequencesWithoutAFrameOrWithPixelsItCannotPlaceNamingTheFrame) {
  EXPECT_NE(errorOf([] { SequenceReplay(sequence({false, false}), "a.seq.mha", 0.1); }).find("a.seq.mha"),
            std::string::npos);
  TrackedSequence oblong = sequence({true, true, true});
  oblong.frames[1].rMi.block<3, 1>(0, 1) *= 1.1;
  EXPECT_NE(errorOf([&] {
              SequenceReplay(oblong, "b.seq.mha", 0.1);
            }).find("b.seq.mha: Seq_Frame0001_ImageToReferenceTransform: expected square pixels"),
            std::string::npos);
  TrackedSequence sheared = sequence({true, true, true});
  sheared.frames[2].rMi.block<3, 1>(0, 1) += 0.05 * sheared.frames[2].rMi.block<3, 1>(0, 0);
  EXPECT_NE(errorOf([&] { SequenceReplay(sheared, "c.seq.mha", 0.1); }).find("Seq_Frame0002"), std::string::npos);
  TrackedSequence zoomed = sequence({true, false, true});
  zoomed.frames[2].rMi.block<3, 2>(0, 0) *= 2;
  const std::string e = errorOf([&] { SequenceReplay(zoomed, "d.seq.mha", 0.1); });
  EXPECT_NE(e.find("Seq_Frame0002_ImageToReferenceTransform: expected the pixel size of the first valid frame"),
            std::string::npos)
      << e;
  zoomed.frames[2].valid = false;  // an invalid frame's transform is not read
  EXPECT_NO_THROW(SequenceReplay(zoomed, "d.seq.mha", 0.1));
}
