/** MjpegAviWriter: the RIFF structure read back field by field (sizes, frame count, index)
 *  and each frame decoded by libjpeg-turbo's decompressor against what was written. */
#include <turbojpeg.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "scratch.h"
#include "usvs/Error.h"
#include "usvs/MjpegAvi.h"

using namespace usvs;
namespace fs = std::filesystem;

namespace {

std::uint32_t le32(const std::string& b, std::size_t at) {
  return std::uint32_t((unsigned char)b[at]) | std::uint32_t((unsigned char)b[at + 1]) << 8 |
         std::uint32_t((unsigned char)b[at + 2]) << 16 | std::uint32_t((unsigned char)b[at + 3]) << 24;
}

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/** Frame k: a bright disc moving right on a grey ramp. */
cv::Mat3b frame(int k) {
  cv::Mat3b f(48, 64);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) f(y, x) = cv::Vec3b(uchar(2 * x), uchar(3 * y), 90);
  cv::circle(f, {12 + 8 * k, 24}, 8, cv::Scalar(40, 200, 240), cv::FILLED);
  return f;
}

}  // namespace

TEST(MjpegAvi, WritesARiffAviWhoseIndexedFramesDecodeToTheImages) {
  const fs::path path = test::scratch("mjpeg_avi", "ok") / "run.avi";
  {
    MjpegAviWriter writer(path.string(), 25.0, {64, 48});
    for (int k = 0; k < 3; ++k) writer.write(frame(k));
    writer.close();
    EXPECT_EQ(writer.frames(), 3);
  }
  const std::string b = bytesOf(path);
  ASSERT_GT(b.size(), 232u);
  EXPECT_EQ(b.substr(0, 4), "RIFF");
  EXPECT_EQ(le32(b, 4), b.size() - 8);
  EXPECT_EQ(b.substr(8, 4), "AVI ");
  EXPECT_EQ(b.substr(24, 4), "avih");
  EXPECT_EQ(le32(b, 32), 40000u);  // µs per frame at 25 Hz
  EXPECT_EQ(le32(b, 48), 3u);      // frames
  EXPECT_EQ(le32(b, 64), 64u);
  EXPECT_EQ(le32(b, 68), 48u);
  EXPECT_EQ(b.substr(108, 8), "vidsMJPG");
  EXPECT_EQ(le32(b, 128) * 25, le32(b, 132) * 1);  // rate / scale = 25
  EXPECT_EQ(le32(b, 140), 3u);                     // stream length
  EXPECT_EQ(b.substr(220, 4), "movi");
  const std::size_t idx1 = 220 + le32(b, 216);
  ASSERT_EQ(b.substr(idx1, 4), "idx1");
  ASSERT_EQ(le32(b, idx1 + 4), 48u);
  tjhandle decoder = tjInitDecompress();
  for (int k = 0; k < 3; ++k) {
    const std::size_t entry = idx1 + 8 + 16 * k;
    EXPECT_EQ(b.substr(entry, 4), "00dc");
    const std::size_t at = 220 + le32(b, entry + 8), size = le32(b, entry + 12);
    ASSERT_EQ(b.substr(at, 4), "00dc");
    ASSERT_EQ(le32(b, at + 4), size);
    cv::Mat3b decoded(48, 64);
    ASSERT_EQ(tjDecompress2(decoder, reinterpret_cast<const unsigned char*>(b.data() + at + 8), size, decoded.data, 64,
                            int(decoded.step), 48, TJPF_BGR, 0),
              0)
        << tjGetErrorStr2(decoder);
    const cv::Mat3b written = frame(k);
    EXPECT_LT(cv::norm(decoded, written, cv::NORM_L1) / double(written.total() * 3), 4.0) << "frame " << k;
  }
  tjDestroy(decoder);
}

TEST(MjpegAvi, RefusesAnUnwritablePathAndReportsALostFrameAtClose) {
  const fs::path dir = test::scratch("mjpeg_avi", "bad");
  EXPECT_THROW(MjpegAviWriter((dir / "missing" / "run.avi").string(), 25.0, {64, 48}), InputError);
  MjpegAviWriter writer((dir / "run.avi").string(), 25.0, {64, 48});
  writer.write(frame(0));
  writer.write(cv::Mat3b(10, 10, cv::Vec3b(0, 0, 0)));  // another size: lost
  writer.write(frame(1));                               // dropped after the loss
  try {
    writer.close();
    FAIL() << "close() did not report the lost frame";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run.avi"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frames written: 1"), std::string::npos) << e.what();
  }
}
