// B-mode image files: the scan mask rule on drawn scans, PNG reading (grey rules, pixel size, the
// mask) and refused files. DICOM files are checked against pydicom in python_tests/test_dicom.py.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "scratch.h"
#include "usvs/BModeImage.h"
#include "usvs/Error.h"
#include "usvs/PngFile.h"

using namespace usvs;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return test::scratch("bmode_image", name); }

/** Speckle-like grey levels in [30, 200] where `where` is set, 0 elsewhere. */
cv::Mat1b speckleIn(const cv::Mat1b& where) {
  cv::Mat1b grey(where.size());
  cv::RNG rng(7);
  rng.fill(grey, cv::RNG::UNIFORM, 30, 201);
  grey.setTo(0, where == 0);
  return grey;
}

cv::Mat1b rectangleMask(cv::Size size, cv::Rect r) {
  cv::Mat1b m(size, uchar(0));
  m(r).setTo(255);
  return m;
}

/** The mask with BScan::scan's convention undone: every pixel 255 when empty. */
cv::Mat1b full(const cv::Mat1b& scan, cv::Size size) { return scan.empty() ? cv::Mat1b(size, uchar(255)) : scan; }

}  // namespace

TEST(ScanMask, LinearScanIsItsRectangleWithItsShadowAndWithoutTheTextBesideIt) {
  const cv::Size size(200, 160);
  const cv::Rect scan(40, 10, 110, 130);
  cv::Mat1b grey = speckleIn(rectangleMask(size, scan));
  // A black acoustic shadow at the scan's left edge, as black as the surroundings it touches.
  grey(cv::Rect(40, 50, 25, 50)).setTo(0);
  // Text standing in the surroundings.
  grey(cv::Rect(5, 5, 20, 8)).setTo(255);
  const cv::Mat1b mask = scanMask(grey, cv::Mat1b(), cv::Rect(0, 0, size.width, size.height));
  ASSERT_FALSE(mask.empty());
  EXPECT_EQ(cv::countNonZero(mask != rectangleMask(size, scan)), 0);
}

TEST(ScanMask, SectorLosesItsBlackSurroundingsAndKeepsADarkCystInside) {
  const cv::Size size(240, 200);
  cv::Mat1b sector(size, uchar(0));
  cv::ellipse(sector, cv::Point(120, 10), cv::Size(180, 180), 0, 50, 130, cv::Scalar(255), cv::FILLED);
  cv::Mat1b grey = speckleIn(sector);
  cv::circle(grey, cv::Point(120, 110), 20, cv::Scalar(0), cv::FILLED);  // anechoic cyst
  const cv::Mat1b mask = scanMask(grey, cv::Mat1b(), cv::Rect(0, 0, size.width, size.height));
  ASSERT_FALSE(mask.empty());
  // The convex hull of the drawn (convex) sector: all of it, and at most one pixel more at its edge.
  EXPECT_EQ(cv::countNonZero(sector & ~mask), 0);
  cv::Mat1b grown;
  cv::dilate(sector, grown, cv::Mat());
  EXPECT_EQ(cv::countNonZero(mask & ~grown), 0);
  EXPECT_EQ(mask(110, 120), 255);  // the cyst's centre is scan
  EXPECT_EQ(mask(5, 5), 0);
  EXPECT_EQ(mask(190, 20), 0);
}

TEST(ScanMask, OverlaysAndPixelsOutsideTheRegionAreNotScan) {
  const cv::Size size(120, 100);
  const cv::Mat1b grey = speckleIn(cv::Mat1b(size, uchar(255)));
  cv::Mat1b overlay(size, uchar(0));
  overlay(cv::Rect(50, 40, 10, 10)).setTo(255);
  const cv::Rect region(10, 5, 100, 90);
  const cv::Mat1b mask = scanMask(grey, overlay, region);
  ASSERT_FALSE(mask.empty());
  cv::Mat1b expected = rectangleMask(size, region);
  expected.setTo(0, overlay);
  EXPECT_EQ(cv::countNonZero(mask != expected), 0);
}

TEST(ScanMask, EmptyWhenEveryPixelIsScan) {
  const cv::Mat1b grey = speckleIn(cv::Mat1b(64, 48, uchar(255)));
  EXPECT_TRUE(scanMask(grey, cv::Mat1b(), cv::Rect(0, 0, 48, 64)).empty());
}

TEST(BModeImage, ColourPngIsReadAsItsLumaWithColourOverlaysOutOfTheScan) {
  const fs::path dir = scratch("colour");
  cv::Mat3b bgr(80, 100, cv::Vec3b(0, 0, 0));
  cv::RNG rng(3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const int g = rng.uniform(30, 201);
      bgr(y, x) = cv::Vec3b(uchar(g + 6), uchar(g), uchar(g - 4));  // a scanner's tinted grey scale
    }
  bgr(cv::Rect(20, 30, 8, 6)).setTo(cv::Vec3b(0, 0, 220));  // red Doppler colour
  const std::string path = (dir / "b.png").string();
  ASSERT_TRUE(writePngImage(path, bgr));
  const BModeImage image = readBModeImage(path, 0, 0.3e-3);
  cv::Mat1b luma;
  cv::cvtColor(bgr, luma, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(image.bscan.pixels != luma), 0);
  EXPECT_EQ(image.bscan.geometry.width, 100);
  EXPECT_EQ(image.bscan.geometry.height, 80);
  EXPECT_DOUBLE_EQ(image.bscan.geometry.pixel_m, 0.3e-3);
  EXPECT_EQ(image.pixel_source, PixelSizeSource::config);
  EXPECT_STREQ(toString(image.pixel_source), "config");
  EXPECT_EQ(image.frame_count, 1);
  EXPECT_EQ(image.region, cv::Rect(0, 0, 100, 80));
  const cv::Mat1b scan = full(image.bscan.scan, luma.size());
  EXPECT_EQ(cv::countNonZero(scan(cv::Rect(20, 30, 8, 6))), 0);
  EXPECT_EQ(cv::countNonZero(scan), 100 * 80 - 8 * 6);
}

TEST(BModeImage, SixteenBitPngIsScaledToEightBits) {
  const fs::path dir = scratch("sixteen");
  cv::Mat_<std::uint16_t> wide(20, 30);
  for (int y = 0; y < wide.rows; ++y)
    for (int x = 0; x < wide.cols; ++x) wide(y, x) = std::uint16_t(257 * ((7 * y + 11 * x) % 256) + (x % 2) * 128);
  const std::string path = (dir / "w.png").string();
  ASSERT_TRUE(writePngImage(path, wide));
  const BModeImage image = readBModeImage(path, 0, 0.2e-3);
  for (int y = 0; y < wide.rows; ++y)
    for (int x = 0; x < wide.cols; ++x)
      ASSERT_EQ(int(image.bscan.pixels(y, x)), int(std::lround(wide(y, x) * 255.0 / 65535.0))) << x << "," << y;
}

TEST(BModeImage, RefusesFilesThatAreNeitherPngNorDicomAndAFrameAPngHasNot) {
  const fs::path dir = scratch("bad");
  const std::string text = (dir / "notes.txt").string();
  std::ofstream(text) << "not an image\n";
  try {
    readBModeImage(text, 0, 0.2e-3);
    FAIL() << "accepted a text file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("DICM at byte 128"), std::string::npos) << e.what();
  }
  const std::string png = (dir / "b.png").string();
  ASSERT_TRUE(writePngImage(png, cv::Mat1b(32, 32, uchar(90))));
  try {
    readBModeImage(png, 1, 0.2e-3);
    FAIL() << "accepted --frame 1 of a PNG";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--frame 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(png), std::string::npos) << e.what();
  }
  const std::string tiny = (dir / "tiny.png").string();
  ASSERT_TRUE(writePngImage(tiny, cv::Mat1b(8, 40, uchar(90))));
  EXPECT_THROW(readBModeImage(tiny, 0, 0.2e-3), InputError);
  EXPECT_THROW(readBModeImage((dir / "missing.dcm").string(), 0, 0.2e-3), InputError);
}
