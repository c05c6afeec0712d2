// Volume files: ITK formats (MetaImage, NRRD, NIfTI) and PNG stacks round-trip with their
// geometry; other voxel types are windowed to grey; corrupt files are refused.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <Eigen/Geometry>

#include "input_error.h"
#include "scratch.h"
#include "usvs/Error.h"
#include "usvs/PngFile.h"
#include "usvs/Simulator.h"
#include "usvs/VolumeIO.h"

using namespace usvs;
using usvs::test::errorOf;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return test::scratch("volume_io", name); }

Volume patterned() {
  VolumeGeometry g;
  g.size = {23, 17, 9};
  g.spacing_m = {0.15e-3, 0.05e-3, 0.3e-3};
  g.origin_m = {-1.5e-3, 2e-3, -0.75e-3};
  Volume v(g);
  for (std::size_t q = 0; q < g.voxelCount(); ++q) v.data()[q] = static_cast<std::uint8_t>((q * 37) % 251);
  return v;
}

/** Same grid and voxels; \p tolerance bounds the geometry's differences (metres, cosines). */
void expectSame(const Volume& a, const Volume& b, double tolerance = 1e-12) {
  EXPECT_EQ(a.geometry().size, b.geometry().size);
  EXPECT_LT((a.geometry().spacing_m - b.geometry().spacing_m).norm(), tolerance);
  EXPECT_LT((a.geometry().origin_m - b.geometry().origin_m).norm(), tolerance);
  EXPECT_LT((a.geometry().direction - b.geometry().direction).norm(), tolerance);
  EXPECT_TRUE(std::equal(a.data(), a.data() + a.geometry().voxelCount(), b.data()));
}

constexpr double kMax = 1e9;

}  // namespace

Volume rotated() {
  Volume v = patterned();
  VolumeGeometry g = v.geometry();
  g.direction = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return Volume(g, std::vector<std::uint8_t>(v.data(), v.data() + g.voxelCount()));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(VolumeFile, RoundTripOfEachFormatWithItsGeometry) {
  const fs::path dir = scratch("formats");
  const Volume v = rotated();
  for (const char* name : {"v.mhd", "v.mha", "v.nrrd", "v.nhdr", "v.nii", "v.nii.gz"}) {
    SCOPED_TRACE(name);
    writeVolumeFile((dir / name).string(), v);
    // NIfTI stores the geometry in 32-bit floats (its qform).
    const bool nifti = std::string(name).find(".nii") != std::string::npos;
    expectSame(v, readVolumeFile((dir / name).string(), GreyWindow{}, kMax), nifti ? 1e-7 : 1e-12);
  }
  EXPECT_TRUE(fs::exists(dir / "v.raw"));
  // Written whole or not at all: no temporary file is left beside them.
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".usvs_part"), std::string::npos) << entry.path();
}

TEST(VolumeFile, WorldPointsFollowTheDirectionCosines) {
  const VolumeGeometry g = rotated().geometry();
  const Eigen::Vector3d q(3.25, 7.5, 1.75);
  const Eigen::Vector3d wP = g.toWorld(q);
  EXPECT_LT((g.toVoxel(wP) - q).norm(), 1e-12);
  EXPECT_LT((wP - (g.origin_m + g.direction * q.cwiseProduct(g.spacing_m))).norm(), 1e-15);
}

TEST(VolumeFile, MapsOtherVoxelTypesByTheWindow) {
  const fs::path dir = scratch("window");
  // A MetaImage of 16-bit signed voxels −1000, 0, 1000, 3000, written by hand.
  const std::vector<std::int16_t> values{-1000, 0, 1000, 3000};
  std::ofstream(dir / "s.mhd") << "ObjectType = Image\nNDims = 3\nDimSize = 4 1 1\nElementType = MET_SHORT\n"
                                  "ElementSpacing = 1 1 1\nElementDataFile = s.raw\n";
  std::ofstream(dir / "s.raw", std::ios::binary)
      .write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * 2));
  const Volume full = readVolumeFile((dir / "s.mhd").string(), GreyWindow{}, kMax);  // the data's range
  EXPECT_EQ(std::vector<int>(full.data(), full.data() + 4), (std::vector<int>{0, 64, 128, 255}));
  const Volume windowed = readVolumeFile((dir / "s.mhd").string(), GreyWindow{0.0, 1000.0}, kMax);
  EXPECT_EQ(std::vector<int>(windowed.data(), windowed.data() + 4), (std::vector<int>{0, 0, 255, 255}));
}

TEST(VolumeFile, RefusesCorruptFilesNamingThem) {
  const fs::path dir = scratch("corrupt");
  writeVolumeFile((dir / "v.mhd").string(), patterned());
  const std::string header = slurp(dir / "v.mhd");
  auto variant = [&](const std::string& from, const std::string& to) {
    std::string h = header;
    EXPECT_NE(h.find(from), std::string::npos) << from;
    if (h.find(from) != std::string::npos) h.replace(h.find(from), from.size(), to);
    std::ofstream(dir / "w.mhd") << h;
    const std::string e = errorOf([&] { readVolumeFile((dir / "w.mhd").string(), GreyWindow{}, kMax); });
    EXPECT_NE(e.find("w.mhd"), std::string::npos) << e;
    return e;
  };
  EXPECT_NE(variant("DimSize = 23 17 9", "DimSize = 23 17 10").find("voxels"), std::string::npos);
  EXPECT_NE(variant("MET_UCHAR", "MET_FLOAT").find("32-bit float"), std::string::npos);
  EXPECT_NE(variant("CompressedData = False", "CompressedData = True").find("voxels"), std::string::npos);
  EXPECT_NE(variant("NDims = 3", "NDims = 4").find("header"), std::string::npos);  // 4 dimensions, 3 sizes
  EXPECT_NE(
      variant("ElementType = MET_UCHAR", "ElementNumberOfChannels = 3\nElementType = MET_UCHAR").find("components"),
      std::string::npos);
  EXPECT_NE(variant("TransformMatrix = 1 0 0 0 1 0 0 0 1", "TransformMatrix = 1 0 0 0.5 1 0 0 0 1").find("orthonormal"),
            std::string::npos);
  EXPECT_NE(variant("ElementDataFile = v.raw", "ElementDataFile = missing.raw").find("w.mhd"), std::string::npos);
  // Too large for the memory limit: refused from the header, before allocating.
  EXPECT_NE(variant("DimSize = 23 17 9", "DimSize = 100000 100000 100000").find("max_memory_mb"), std::string::npos);
  EXPECT_NE(errorOf([&] { readVolumeFile((dir / "absent.mhd").string(), GreyWindow{}, kMax); }).find("absent.mhd"),
            std::string::npos);
  std::ofstream(dir / "v.xyz") << "not a volume";
  EXPECT_NE(errorOf([&] { readVolumeFile((dir / "v.xyz").string(), GreyWindow{}, kMax); }).find("'.xyz'"),
            std::string::npos);
  // A 2D image where a volume is expected.
  std::ofstream(dir / "flat.mha") << "ObjectType = Image\nNDims = 2\nDimSize = 2 2\nElementType = MET_UCHAR\n"
                                     "ElementDataFile = LOCAL\nabcd";
  EXPECT_NE(errorOf([&] { readVolumeFile((dir / "flat.mha").string(), GreyWindow{}, kMax); }).find("2 dimensions"),
            std::string::npos);
  std::ofstream(dir / "time.mha") << "ObjectType = Image\nNDims = 4\nDimSize = 1 1 1 4\nElementType = MET_UCHAR\n"
                                     "ElementDataFile = LOCAL\nabcd";
  EXPECT_NE(errorOf([&] { readVolumeFile((dir / "time.mha").string(), GreyWindow{}, kMax); }).find("4 dimensions"),
            std::string::npos);
}

TEST(VolumeFile, RefusesOutputNamesItCannotWrite) {
  EXPECT_NE(errorOf([&] { requireVolumeFileName("v.png", "--out"); }).find("--out v.png"), std::string::npos);
  EXPECT_NE(errorOf([&] { requireVolumeFileName("/no/such/folder/v.nrrd", "--out"); }).find("existing folder"),
            std::string::npos);
  EXPECT_EQ(errorOf([&] { requireVolumeFileName("v.nii.gz", "--out"); }), "");
}

TEST(PngStack, RoundTripOfParallelSlices) {
  const fs::path dir = scratch("stack");
  const Volume v = patterned();
  const VolumeGeometry& g = v.geometry();
  for (int k = 0; k < g.size.z(); ++k) {
    cv::Mat1b slice(g.size.y(), g.size.x());
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) slice(j, i) = v.at(i, j, k);
    char name[32];
    std::snprintf(name, sizeof name, "scan_%03d.png", k);
    writePngImage((dir / name).string(), slice);
  }
  const Volume w = readPngStack(dir.string(), {g.spacing_m.x(), g.spacing_m.y()}, g.spacing_m.z(), g.origin_m, kMax);
  expectSame(v, w);
}

TEST(PngStack, RefusesMismatchedSizesNamingTheFile) {
  const fs::path dir = scratch("mismatch");
  writePngImage((dir / "a.png").string(), cv::Mat1b(10, 12, uchar(5)));
  writePngImage((dir / "b.png").string(), cv::Mat1b(11, 12, uchar(5)));
  const std::string e = errorOf([&] { readPngStack(dir.string(), {1e-4, 1e-4}, 1e-4, {0, 0, 0}, kMax); });
  EXPECT_NE(e.find("b.png"), std::string::npos) << e;
  EXPECT_NE(e.find("12×10"), std::string::npos) << e;
}

TEST(PngStack, RefusesEmptyFolderAndCorruptPng) {
  const fs::path dir = scratch("empty");
  EXPECT_NE(errorOf([&] { readPngStack(dir.string(), {1e-4, 1e-4}, 1e-4, {0, 0, 0}, kMax); }).find("no .png"),
            std::string::npos);
  std::ofstream(dir / "broken.png") << "not a png";
  EXPECT_NE(errorOf([&] { readPngStack(dir.string(), {1e-4, 1e-4}, 1e-4, {0, 0, 0}, kMax); }).find("broken.png"),
            std::string::npos);
}

TEST(PngStructure, AcceptsAValidPngAndRefusesDamagedOnesBeforeDecoding) {
  const fs::path dir = scratch("damaged");
  const fs::path good = dir / "good.png";
  writePngImage(good.string(), cv::Mat1b(12, 10, uchar(7)));
  std::ifstream in(good, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::vector<unsigned char> read = readPngFile(good.string());
  EXPECT_EQ(std::string(read.begin(), read.end()), bytes);  // the whole file, for decodePng
  const cv::Mat decoded = decodePng(read, good.string());
  ASSERT_EQ(decoded.size(), cv::Size(10, 12));
  EXPECT_EQ(decoded.at<uchar>(5, 5), 7);
  struct Damage {
    std::string name, bytes, message;
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = char(flipped[bytes.size() / 2] ^ 0x10);  // a bit inside a chunk's data
  const std::vector<Damage> damages{{"flipped.png", flipped, "wrong CRC"},
                                    {"truncated.png", bytes.substr(0, bytes.size() - 20), "truncated"},
                                    {"nosignature.png", "GIF89a" + bytes.substr(6), "no PNG signature"},
                                    {"missing.png", "", "cannot open"}};
  for (const Damage& d : damages) {
    if (d.name != "missing.png") std::ofstream(dir / d.name, std::ios::binary) << d.bytes;
    const std::string e = errorOf([&] { readPngFile((dir / d.name).string()); });
    EXPECT_NE(e.find(d.name), std::string::npos) << e;
    EXPECT_NE(e.find(d.message), std::string::npos) << d.name << ": " << e;
  }
}

TEST(VolumeCache, BuildsOnceThenLoadsTheSameVolume) {
  Config c = loadConfig(defaultConfigPath(), {"volume.min_mm=[-3, 30, -2]", "volume.max_mm=[3, 34, 2]"});
  c.volume.cache_dir = scratch("cache").string();
  const auto object = makeObject(c.object);
  double build_s = 0, load_s = 0;
  const Volume built = obtainVolume(c, object.get(), nullptr, &build_s, &load_s);
  EXPECT_GT(build_s, 0.0);
  EXPECT_TRUE(fs::exists(volumeCachePath(c)));
  const Volume loaded = obtainVolume(c, object.get(), nullptr, &build_s, &load_s);
  EXPECT_EQ(build_s, 0.0);
  EXPECT_GT(load_s, 0.0);
  expectSame(built, loaded);
  // Other parameters, another cache entry.
  Config d = c;
  d.seed = 99;
  EXPECT_NE(volumeCachePath(c), volumeCachePath(d));
}

TEST(VolumeCache, RefusesAVolumeTooLargeForMemoryBeforeBuilding) {
  Config c = loadConfig(defaultConfigPath(), {"volume.voxel_mm=[0.01, 0.01, 0.01]", "volume.max_memory_mb=512"});
  const std::string e = errorOf([&] { obtainVolume(c, nullptr, nullptr); });
  EXPECT_NE(e.find("max_memory_mb"), std::string::npos) << e;
}
