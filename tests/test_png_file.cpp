/** PngFile: decoding checked against PNGs built here byte by byte (zlib's deflate of filter-0
 *  scanlines, with their CRCs), so that libspng is checked by an independent encoder; writing
 *  checked by reading back. */
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "scratch.h"
#include "usvs/Error.h"
#include "usvs/PngFile.h"

using namespace usvs;
namespace fs = std::filesystem;

namespace {

void put32(std::vector<unsigned char>& b, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) b.push_back((unsigned char)((v >> (8 * i)) & 0xFF));
}

void chunk(std::vector<unsigned char>& png, const char* type, const std::vector<unsigned char>& data) {
  put32(png, std::uint32_t(data.size()));
  const std::size_t start = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data.begin(), data.end());
  put32(png, std::uint32_t(crc32(0L, &png[start], uInt(png.size() - start))));
}

/** A PNG of \p width × \p rows.size(), colour type \p colour, \p depth bits, each row's bytes
 *  as given (filter 0), with a PLTE chunk when \p palette is not empty. */
std::vector<unsigned char> pngOf(int width, int depth, int colour, const std::vector<std::vector<unsigned char>>& rows,
                                 const std::vector<unsigned char>& palette = {}) {
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<unsigned char> ihdr;
  put32(ihdr, std::uint32_t(width));
  put32(ihdr, std::uint32_t(rows.size()));
  ihdr.insert(ihdr.end(), {(unsigned char)depth, (unsigned char)colour, 0, 0, 0});
  chunk(png, "IHDR", ihdr);
  if (!palette.empty()) chunk(png, "PLTE", palette);
  std::vector<unsigned char> raw;
  for (const auto& row : rows) {
    raw.push_back(0);
    raw.insert(raw.end(), row.begin(), row.end());
  }
  uLongf size = compressBound(uLong(raw.size()));
  std::vector<unsigned char> idat(size);
  EXPECT_EQ(compress(idat.data(), &size, raw.data(), uLong(raw.size())), Z_OK);
  idat.resize(size);
  chunk(png, "IDAT", idat);
  chunk(png, "IEND", {});
  return png;
}

}  // namespace

TEST(PngFile, DecodesGreyLevelsOfEightAndSixteenBitsAsStored) {
  const cv::Mat grey = decodePng(pngOf(3, 8, 0, {{0, 7, 255}, {128, 1, 2}}), "grey.png");
  ASSERT_EQ(grey.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(grey != (cv::Mat1b(2, 3) << 0, 7, 255, 128, 1, 2)), 0);
  const cv::Mat wide = decodePng(pngOf(2, 16, 0, {{0x01, 0x02, 0xFF, 0x00}}), "wide.png");  // big-endian samples
  ASSERT_EQ(wide.type(), CV_16UC1);
  EXPECT_EQ(wide.at<std::uint16_t>(0, 0), 0x0102);
  EXPECT_EQ(wide.at<std::uint16_t>(0, 1), 0xFF00);
  const cv::Mat nibbles = decodePng(pngOf(2, 4, 0, {{0xF3}}), "four_bits.png");  // scaled to 8 bits
  ASSERT_EQ(nibbles.type(), CV_8UC1);
  EXPECT_EQ(nibbles.at<uchar>(0, 0), 255);
  EXPECT_EQ(nibbles.at<uchar>(0, 1), 51);
}

TEST(PngFile, DecodesColourInOpenCvsOrderAndDropsTheAlphaOfGrey) {
  const cv::Mat rgb = decodePng(pngOf(1, 8, 2, {{10, 20, 30}}), "rgb.png");
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
  const cv::Mat rgba = decodePng(pngOf(1, 8, 6, {{10, 20, 30, 40}}), "rgba.png");
  ASSERT_EQ(rgba.type(), CV_8UC4);
  EXPECT_EQ(rgba.at<cv::Vec4b>(0, 0), cv::Vec4b(30, 20, 10, 40));
  const cv::Mat rgb16 = decodePng(pngOf(1, 16, 2, {{1, 2, 3, 4, 5, 6}}), "rgb16.png");
  ASSERT_EQ(rgb16.type(), CV_16UC3);
  EXPECT_EQ(rgb16.at<cv::Vec3w>(0, 0), cv::Vec3w(0x0506, 0x0304, 0x0102));
  const cv::Mat rgba16 = decodePng(pngOf(1, 16, 6, {{1, 2, 3, 4, 5, 6, 7, 8}}), "rgba16.png");
  ASSERT_EQ(rgba16.type(), CV_16UC4);
  EXPECT_EQ(rgba16.at<cv::Vec4w>(0, 0), cv::Vec4w(0x0506, 0x0304, 0x0102, 0x0708));
  const cv::Mat grey = decodePng(pngOf(2, 8, 4, {{50, 255, 60, 0}}), "ga.png");
  ASSERT_EQ(grey.type(), CV_8UC1);
  EXPECT_EQ(grey.at<uchar>(0, 0), 50);
  EXPECT_EQ(grey.at<uchar>(0, 1), 60);
  const cv::Mat indexed = decodePng(pngOf(2, 8, 3, {{1, 0}}, {1, 2, 3, 200, 100, 50}), "plte.png");
  ASSERT_EQ(indexed.type(), CV_8UC3);
  EXPECT_EQ(indexed.at<cv::Vec3b>(0, 0), cv::Vec3b(50, 100, 200));
  EXPECT_EQ(indexed.at<cv::Vec3b>(0, 1), cv::Vec3b(3, 2, 1));
}

TEST(PngFile, RefusesUndecodableBytesNamingTheFile) {
  std::vector<unsigned char> png = pngOf(2, 8, 0, {{1, 2}});
  png[8 + 8 + 9] = 9;  // IHDR colour type 9 does not exist (the CRC is not checked here)
  try {
    decodePng(png, "bad.png");
    FAIL() << "decoded colour type 9";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.png"), std::string::npos) << e.what();
  }
}

TEST(PngFile, RefusesAHeaderOfMoreThanAGibibyteBeforeAllocatingIt) {
  // IHDR says 40000 × 40000 RGB, 4.8 GB; the rows' data is short (the size is refused first).
  const std::vector<unsigned char> huge = pngOf(40000, 8, 2, std::vector<std::vector<unsigned char>>(40000, {1, 2, 3}));
  try {
    decodePng(huge, "huge.png");
    FAIL() << "decoded a 4.8 GB image";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("40000×40000"), std::string::npos) << e.what();
  }
}

TEST(PngFile, WritesGreyWideAndColourImagesThatReadBackTheSame) {
  const fs::path dir = test::scratch("png_file", "write");
  cv::RNG rng(5);
  cv::Mat1b grey(17, 23);
  cv::Mat_<std::uint16_t> wide(9, 11);
  cv::Mat3b bgr(13, 7);
  rng.fill(grey, cv::RNG::UNIFORM, 0, 256);
  rng.fill(wide, cv::RNG::UNIFORM, 0, 65536);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  for (const cv::Mat& image : {cv::Mat(grey), cv::Mat(wide), cv::Mat(bgr), cv::Mat(bgr(cv::Rect(1, 2, 5, 9)))}) {
    const std::string path = (dir / "image.png").string();
    ASSERT_TRUE(writePngImage(path, image));
    const cv::Mat back = readPngImage(path);
    ASSERT_EQ(back.type(), image.type());
    ASSERT_EQ(back.size(), image.size());
    EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
  }
  EXPECT_FALSE(writePngImage((dir / "f.png").string(), cv::Mat1f(3, 3, 0.5f)));
  EXPECT_FALSE(writePngImage((dir / "missing" / "g.png").string(), grey));
}
