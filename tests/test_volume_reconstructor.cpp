// Tracked sequences: a known volume sliced along a freehand-like path, written as a PLUS
// sequence metafile, read back and reconstructed, matches the volume where the sweep covers it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "input_error.h"
#include "scratch.h"
#include "usvs/Error.h"
#include "usvs/Pose.h"
#include "usvs/Slicer.h"
#include "usvs/TrackedSequence.h"
#include "usvs/VolumeReconstructor.h"

using namespace usvs;
using usvs::test::errorOf;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return test::scratch("reconstructor", name); }

/** A smooth grey pattern (periods of 8 to 14 mm) on a 40 × 40 × 40 mm grid of 0.5 mm voxels. */
Volume smoothVolume() {
  VolumeGeometry g;
  g.size = {81, 81, 81};
  g.spacing_m = Eigen::Vector3d::Constant(0.5e-3);
  g.origin_m = {-20e-3, 0.0, -20e-3};
  Volume v(g);
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d P = g.toWorld(Eigen::Vector3d(i, j, k)) * 1e3;
        const double grey = 128 + 50 * std::sin(P.x() / 8.0 * 2 * M_PI / 2) * std::cos(P.y() / 14.0 * 2 * M_PI / 2) +
                            40 * std::sin(P.z() / 11.0 * 2 * M_PI / 2 + 0.3);
        v.at(i, j, k) = std::uint8_t(std::lround(grey));
      }
  return v;
}

/** A freehand-like path: along z with lateral drift and a few degrees of wobble. */
std::vector<vpHomogeneousMatrix> freehandPath(int frames) {
  std::vector<vpHomogeneousMatrix> path;
  for (int n = 0; n < frames; ++n) {
    const double t = double(n) / (frames - 1);
    const double z = -12e-3 + 24e-3 * t;
    const double x = 1.5e-3 * std::sin(5.0 * t), y = 6e-3 + 0.5e-3 * std::cos(3.0 * t);
    const double rx = 4 * M_PI / 180 * std::sin(4.0 * t), ry = 3 * M_PI / 180 * std::sin(7.0 * t + 1);
    path.emplace_back(x, y, z, rx, ry, 0.02 * std::sin(3.0 * t));
  }
  return path;
}

/** rMi [mm] of the slicer's pixel (u, v) at probe pose wMp (ImageGeometry's pixel convention). */
Eigen::Matrix4d imageToReference(const vpHomogeneousMatrix& wMp, const ImageGeometry& image) {
  const Eigen::Matrix3d R = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d t = toEigen(wMp.getTranslationVector());
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = R.col(0) * image.pixel_m * 1e3;
  m.block<3, 1>(0, 1) = R.col(1) * image.pixel_m * 1e3;
  m.block<3, 1>(0, 2) = R.col(2);
  m.block<3, 1>(0, 3) = (t - R.col(0) * image.u0() * image.pixel_m) * 1e3;
  return m;
}

/** Writes a PLUS sequence metafile of \p frames with their transforms; \p status of frame n
 *  is its TransformStatus, \p matrix_text (when not empty) replaces frame 0's transform. */
void writeSequence(const fs::path& path, const ImageGeometry& image, const std::vector<BScan>& frames,
                   const std::vector<Eigen::Matrix4d>& rMi, const std::vector<std::string>& status,
                   const std::string& matrix_text = "") {
  std::ofstream out(path, std::ios::binary);
  out << "ObjectType = Image\nNDims = 3\nAnatomicalOrientation = RAI\nBinaryData = True\n"
         "BinaryDataByteOrderMSB = False\nCompressedData = False\n"
      << "DimSize = " << image.width << " " << image.height << " " << frames.size() << "\n"
      << "ElementSpacing = 1 1 1\nOffset = 0 0 0\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nElementType = MET_UCHAR\n"
         "UltrasoundImageOrientation = MF\n";
  out.precision(12);
  for (std::size_t n = 0; n < frames.size(); ++n) {
    char key[32];
    std::snprintf(key, sizeof key, "Seq_Frame%04zu_", n);
    out << key << "FrameNumber = " << n << "\n" << key << "ImageToReferenceTransform =";
    if (n == 0 && !matrix_text.empty())
      out << " " << matrix_text;
    else
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out << " " << rMi[n](r, c);
    out << "\n"
        << key << "ImageToReferenceTransformStatus = " << status[n] << "\n"
        << key << "Timestamp = " << 0.04 * double(n) << "\n";
  }
  out << "ElementDataFile = LOCAL\n";
  for (const BScan& f : frames)
    for (int v = 0; v < image.height; ++v) out.write(reinterpret_cast<const char*>(f.pixels.ptr(v)), image.width);
}

struct Sweep {
  Volume truth = smoothVolume();
  ImageGeometry image{48, 40, 0.5e-3};
  std::vector<BScan> frames;
  std::vector<Eigen::Matrix4d> rMi;
  std::vector<std::string> status;

  Sweep() {
    const Slicer slicer(truth, image, 0.0, 1);
    const auto path = freehandPath(61);
    for (std::size_t n = 0; n < path.size(); ++n) {
      BScan b(image);
      slicer.slice(path[n], b);
      frames.push_back(b);
      rMi.push_back(imageToReference(path[n], image));
      status.push_back(n % 10 == 5 ? "INVALID" : "OK");  // a tracker that loses the probe now and then
    }
  }
};

constexpr double kMax = 1e9;

}  // namespace

TEST(TrackedSequence, ReadsFramesTransformsAndStatus) {
  const Sweep s;
  const fs::path file = scratch("read") / "sweep.seq.mha";
  writeSequence(file, s.image, s.frames, s.rMi, s.status);
  const TrackedSequence seq = readTrackedSequence(file.string(), "ImageToReference", GreyWindow{}, kMax);
  ASSERT_EQ(seq.frames.size(), s.frames.size());
  EXPECT_EQ(seq.width, s.image.width);
  EXPECT_EQ(seq.height, s.image.height);
  EXPECT_EQ(seq.validFrames(), s.frames.size() - 6);
  EXPECT_FALSE(seq.frames[5].valid);
  EXPECT_LT((seq.frames[7].rMi - s.rMi[7]).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(seq.frames[3].timestamp_s, 0.12);
  EXPECT_EQ(seq.frame(9)[20 * s.image.width + 30], s.frames[9].pixels(20, 30));
  EXPECT_NEAR(sequencePixelSize(seq), 0.5e-3, 1e-12);
}

TEST(VolumeReconstructor, RebuildsTheSlicedVolumeWhereTheSweepCovers) {
  const Sweep s;
  const fs::path file = scratch("rebuild") / "sweep.seq.mha";
  writeSequence(file, s.image, s.frames, s.rMi, s.status);
  const TrackedSequence seq = readTrackedSequence(file.string(), "ImageToReference", GreyWindow{}, kMax);
  for (const SplatKind splat : {SplatKind::nearest, SplatKind::trilinear}) {
    ReconstructionOptions options;
    options.splat = splat;
    ReconstructionReport report;
    const Volume v = reconstructVolume(seq, options, file.string(), &report);
    EXPECT_EQ(report.frames_used, 55u);
    EXPECT_EQ(report.frames_skipped, 6u);
    EXPECT_GT(report.swept_voxels, 0u);
    EXPECT_LT(report.hole_fraction, 0.01);
    // Every voxel of the sweep against the original volume at the same world point.
    double total = 0;
    std::size_t compared = 0;
    const VolumeGeometry& g = v.geometry();
    for (int k = 0; k < g.size.z(); ++k)
      for (int j = 0; j < g.size.y(); ++j)
        for (int i = 0; i < g.size.x(); ++i) {
          if (v.at(i, j, k) == 0) continue;
          const float expected = s.truth.sample(g.toWorld(Eigen::Vector3d(i, j, k)));
          if (expected == 0.f) continue;  // outside the original grid
          total += std::abs(double(v.at(i, j, k)) - expected);
          ++compared;
        }
    ASSERT_GT(compared, 10000u);
    const double mean_abs = total / double(compared);
    // The pattern changes by up to ~20 grey levels per mm: a voxel's worth of blur costs a few.
    EXPECT_LT(mean_abs, 4.0) << "splat " << int(splat) << ", " << compared << " voxels";
    RecordProperty(splat == SplatKind::nearest ? "mean_abs_nearest" : "mean_abs_trilinear", std::to_string(mean_abs));
  }
}

TEST(VolumeReconstructor, RefusesAGridOverTheMemoryBound) {
  const Sweep s;
  const fs::path file = scratch("memory") / "sweep.seq.mha";
  writeSequence(file, s.image, s.frames, s.rMi, s.status);
  const TrackedSequence seq = readTrackedSequence(file.string(), "ImageToReference", GreyWindow{}, kMax);
  ReconstructionOptions options;
  options.spacing_m = 0.01e-3;
  options.max_bytes = 64 * 1048576.0;
  EXPECT_NE(errorOf([&] { reconstructVolume(seq, options, file.string()); }).find("max_memory_mb"), std::string::npos);
  // The bound is 4 bytes per voxel (mean and weight) and the region mask's bit, rows padded
  // to whole 64-bit words: a grid of exactly that many bytes passes, one byte less is refused.
  options.spacing_m = 1e-3;
  options.max_bytes = kMax;
  const Eigen::Vector3i n = reconstructVolume(seq, options, file.string()).geometry().size;
  options.max_bytes = double(n.prod()) * 4 + 8.0 * ((n.x() + 63) / 64) * n.y() * n.z();
  EXPECT_NO_THROW(reconstructVolume(seq, options, file.string()));
  options.max_bytes -= 1;
  EXPECT_NE(errorOf([&] { reconstructVolume(seq, options, file.string()); }).find("max_memory_mb"), std::string::npos);
}

namespace {

/** The splatting in double precision, without quantised weights or a running mean: for each
 *  voxel Σw·g, Σw, the number of pixels and the range of their greys. */
struct ExactSplat {
  std::vector<double> sum_wg, sum_w;
  std::vector<int> count, lo, hi;
};

ExactSplat exactSplat(const TrackedSequence& seq, const VolumeGeometry& g, SplatKind splat) {
  const std::size_t voxels = g.voxelCount();
  ExactSplat e{std::vector<double>(voxels), std::vector<double>(voxels), std::vector<int>(voxels),
               std::vector<int>(voxels, 255), std::vector<int>(voxels, 0)};
  const double s_mm = g.spacing_m.x() * 1e3;
  const Eigen::Vector3i& n = g.size;
  for (std::size_t k = 0; k < seq.frames.size(); ++k) {
    if (!seq.frames[k].valid) continue;
    const Eigen::Matrix4d& rMi = seq.frames[k].rMi;
    for (int v = 0; v < seq.height; ++v)
      for (int u = 0; u < seq.width; ++u) {
        // In the grid's box (≥ 0) but for rounding at its corner.
        const Eigen::Vector3d q =
            (((rMi * Eigen::Vector4d(u, v, 0, 1)).head<3>() - g.origin_m * 1e3) / s_mm).cwiseMax(0.0);
        const int grey = seq.frame(k)[std::size_t(v) * seq.width + u];
        auto add = [&](int i, int j, int l, double w) {
          const std::size_t at = (std::size_t(l) * n.y() + j) * n.x() + i;
          e.sum_wg[at] += w * grey, e.sum_w[at] += w, ++e.count[at];
          e.lo[at] = std::min(e.lo[at], grey), e.hi[at] = std::max(e.hi[at], grey);
        };
        if (splat == SplatKind::nearest) {
          const long i = std::lround(q.x()), j = std::lround(q.y()), l = std::lround(q.z());
          if (i >= 0 && j >= 0 && l >= 0 && i < n.x() && j < n.y() && l < n.z()) add(int(i), int(j), int(l), 1.0);
          continue;
        }
        const Eigen::Vector3d f = q.array().floor();
        const int i = int(f.x()), j = int(f.y()), l = int(f.z());
        if (i < 0 || j < 0 || l < 0 || i + 1 >= n.x() || j + 1 >= n.y() || l + 1 >= n.z()) continue;
        const Eigen::Vector3d a = q - f;
        for (int c = 0; c < 8; ++c)
          add(i + (c & 1), j + ((c >> 1) & 1), l + (c >> 2),
              (c & 1 ? a.x() : 1 - a.x()) * ((c >> 1) & 1 ? a.y() : 1 - a.y()) * (c >> 2 ? a.z() : 1 - a.z()));
      }
  }
  return e;
}

}  // namespace

TEST(VolumeReconstructor, MatchesTheExactDoublePrecisionMeanWithinTheFixedPointBound) {
  const Sweep s;
  const fs::path file = scratch("exact") / "sweep.seq.mha";
  writeSequence(file, s.image, s.frames, s.rMi, s.status);
  const TrackedSequence seq = readTrackedSequence(file.string(), "ImageToReference", GreyWindow{}, kMax);
  for (const SplatKind splat : {SplatKind::nearest, SplatKind::trilinear}) {
    ReconstructionOptions options;
    options.splat = splat;
    options.spacing_m = 0.7e-3;
    const Volume v = reconstructVolume(seq, options, file.string());
    const ExactSplat e = exactSplat(seq, v.geometry(), splat);
    double total = 0, worst = 0;
    std::size_t compared = 0, off_by_one = 0;
    for (std::size_t q = 0; q < e.sum_w.size(); ++q) {
      // Voxels whose pixels weigh at least half a pixel: lighter ones may round to no weight.
      if (e.sum_w[q] < 0.5) continue;
      const double exact = e.sum_wg[q] / e.sum_w[q], n = e.count[q];
      const double dev = std::max(e.hi[q] - exact, exact - e.lo[q]);
      // FixedPointMean.h: rounding n/512, weights n·dev/(2·Σr), Σr ≥ 256·Σw − n/2; then the 8-bit rounding.
      const double bound = 0.5 + n / 512.0 + n * dev / (2 * (256 * e.sum_w[q] - n / 2));
      const double err = std::abs(double(v.data()[q]) - exact);
      ASSERT_LE(err, bound) << "voxel " << q << ", splat " << int(splat) << " exact " << exact << " n " << n << " w "
                            << e.sum_w[q] << " dev " << dev << " got " << int(v.data()[q]);
      off_by_one += v.data()[q] != std::lround(exact);
      total += err, worst = std::max(worst, err);
      ++compared;
    }
    ASSERT_GT(compared, 5000u);
    // The 8-bit output is the exact mean rounded but for a few voxels near a half.
    EXPECT_LT(double(off_by_one) / double(compared), 0.02) << "splat " << int(splat);
    EXPECT_LT(total / double(compared), 0.3) << "splat " << int(splat);  // 0.25 from the 8-bit rounding alone
    RecordProperty(splat == SplatKind::nearest ? "off_by_one_nearest" : "off_by_one_trilinear",
                   std::to_string(double(off_by_one) / double(compared)));
  }
}

TEST(VolumeReconstructor, IsBitIdenticalForAnyNumberOfThreads) {
  const Sweep s;
  const fs::path file = scratch("threads") / "sweep.seq.mha";
  writeSequence(file, s.image, s.frames, s.rMi, s.status);
  const TrackedSequence seq = readTrackedSequence(file.string(), "ImageToReference", GreyWindow{}, kMax);
  for (const SplatKind splat : {SplatKind::nearest, SplatKind::trilinear}) {
    ReconstructionOptions options;
    options.splat = splat;
    options.threads = 1;
    ReconstructionReport one_report;
    const Volume one = reconstructVolume(seq, options, file.string(), &one_report);
    const std::size_t voxels = one.geometry().voxelCount();
    for (const int threads : {1, 2, 3, 7}) {
      options.threads = threads;
      ReconstructionReport report;
      const Volume many = reconstructVolume(seq, options, file.string(), &report);
      ASSERT_EQ(many.geometry(), one.geometry());
      EXPECT_TRUE(std::equal(one.data(), one.data() + voxels, many.data())) << threads << " threads";
      EXPECT_EQ(report.swept_voxels, one_report.swept_voxels);
      EXPECT_EQ(report.hole_fraction_before, one_report.hole_fraction_before);
      EXPECT_EQ(report.hole_fraction, one_report.hole_fraction);
    }
  }
}

TEST(TrackedSequence, RefusesUnparsableTransformsAndSequencesWithoutValidFrames) {
  const Sweep s;
  const fs::path dir = scratch("bad");
  writeSequence(dir / "garbled.mha", s.image, s.frames, s.rMi, s.status, "1 0 0 0 0 1 0 zero 0 0 1 0 0 0 0 1");
  std::string e = errorOf([&] { readTrackedSequence((dir / "garbled.mha").string(), "ImageToReference", {}, kMax); });
  EXPECT_NE(e.find("garbled.mha: Seq_Frame0000_ImageToReferenceTransform"), std::string::npos) << e;
  writeSequence(dir / "projective.mha", s.image, s.frames, s.rMi, s.status, "1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1");
  e = errorOf([&] { readTrackedSequence((dir / "projective.mha").string(), "ImageToReference", {}, kMax); });
  EXPECT_NE(e.find("0 0 0 1"), std::string::npos) << e;
  writeSequence(dir / "lost.mha", s.image, s.frames, s.rMi, std::vector<std::string>(s.frames.size(), "INVALID"));
  e = errorOf([&] { readTrackedSequence((dir / "lost.mha").string(), "ImageToReference", {}, kMax); });
  EXPECT_NE(e.find("none among 61 frames"), std::string::npos) << e;
  writeSequence(dir / "named.mha", s.image, s.frames, s.rMi, s.status);
  e = errorOf([&] { readTrackedSequence((dir / "named.mha").string(), "ProbeToTracker", {}, kMax); });
  EXPECT_NE(e.find("Seq_Frame0000_ProbeToTrackerTransform"), std::string::npos) << e;
}
