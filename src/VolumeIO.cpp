#include "usvs/VolumeIO.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <vector>

#include <opencv2/core.hpp>

#include "ImageFile.h"
#include "usvs/Error.h"
#include "usvs/PngFile.h"

namespace fs = std::filesystem;

namespace usvs {
void checkVolumeSize(const VolumeGeometry& g, double max_bytes, const std::string& where, double bytes_per_voxel) {
  const double bytes = double(g.size.x()) * g.size.y() * g.size.z() * bytes_per_voxel;
  if (bytes > max_bytes) {
    std::ostringstream os;
    os << g.size.x() << "×" << g.size.y() << "×" << g.size.z() << " voxels (" << bytes / 1048576.0 << " MiB";
    if (bytes_per_voxel != 1.0) os << " at " << bytes_per_voxel << " bytes per voxel of work space";
    os << ")";
    throw InputError(where,
                     "a volume of at most volume.max_memory_mb = " + std::to_string(max_bytes / 1048576.0) + " MiB",
                     os.str());
  }
}

Volume readVolumeFile(const std::string& path, const GreyWindow& window, double max_bytes) {
  ImageFileReader file(path, "a 3D volume");
  const ImageGrid& grid = file.grid();
  VolumeGeometry g;
  for (int a = 0; a < 3; ++a) {
    g.size(a) = grid.size[a];
    g.spacing_m(a) = grid.spacing_mm[a] * 1e-3;
    g.origin_m(a) = grid.origin_mm[a] * 1e-3;
    for (int b = 0; b < 3; ++b) g.direction(b, a) = grid.direction[3 * a + b];
  }
  if (!g.spacing_m.allFinite() || !(g.spacing_m.minCoeff() > 0)) {
    std::ostringstream os;
    os << (g.spacing_m * 1e3).transpose() << " mm";
    throw InputError(path, "a positive voxel spacing", os.str());
  }
  if (!g.origin_m.allFinite()) throw InputError(path, "a finite origin", "NaN or infinity");
  if (!g.direction.allFinite() ||
      !(g.direction.transpose() * g.direction).isApprox(Eigen::Matrix3d::Identity(), 1e-6)) {
    std::ostringstream os;
    os << Eigen::Map<const Eigen::Matrix<double, 1, 9>>(grid.direction.data());
    throw InputError(path, "direction cosines that are orthonormal (a rotation, or a rotation and a flip)", os.str());
  }
  checkVolumeSize(g, max_bytes, path, file.isGrey8() ? 1.0 : 1.0 + file.voxelBytes());
  return Volume(g, file.readGrey(window.min, window.max));
}

void requireVolumeFileName(const std::string& path, const std::string& option) {
  if (!canWriteImageFile(path))
    throw InputError(option + " " + path, "a file name ending .mhd, .mha, .nrrd, .nhdr, .nii or .nii.gz");
  std::error_code ec;
  if (!fs::is_directory(fs::absolute(path).parent_path(), ec))
    throw InputError(option + " " + path, "a file in an existing folder");
}

void writeVolumeFile(const std::string& path, const Volume& volume) {
  const VolumeGeometry& g = volume.geometry();
  ImageGrid grid;
  for (int a = 0; a < 3; ++a) {
    grid.size[a] = g.size(a);
    grid.spacing_mm[a] = g.spacing_m(a) * 1e3;
    grid.origin_mm[a] = g.origin_m(a) * 1e3;
    for (int b = 0; b < 3; ++b) grid.direction[3 * a + b] = g.direction(b, a);
  }
  writeGreyImage(path, grid, volume.data());
}

Volume readPngStack(const std::string& folder, const Eigen::Vector2d& pixel_m, double spacing_m,
                    const Eigen::Vector3d& origin_m, double max_bytes) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder, "a folder of PNG slices", "no such folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (entry.is_regular_file() && ext == ".png") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(folder, "a folder of PNG slices", "no .png file in it");
  std::vector<cv::Mat1b> slices;
  for (const auto& f : files) {
    const cv::Mat1b grey = readGreyPng(f.string());
    if (!slices.empty() && grey.size() != slices.front().size()) {
      std::ostringstream os;
      os << grey.cols << "×" << grey.rows << " px";
      throw InputError(f.string(),
                       "the size of " + files.front().filename().string() + " (" + std::to_string(slices.front().cols) +
                           "×" + std::to_string(slices.front().rows) + " px)",
                       os.str());
    }
    slices.push_back(grey);
    if (slices.size() == 1) {
      VolumeGeometry probe;
      probe.size = {grey.cols, grey.rows, int(files.size())};
      checkVolumeSize(probe, max_bytes, folder);
    }
  }
  VolumeGeometry g;
  g.size = {slices.front().cols, slices.front().rows, int(slices.size())};
  g.spacing_m = {pixel_m.x(), pixel_m.y(), spacing_m};
  g.origin_m = origin_m;
  Volume volume(g);
  const std::size_t plane = std::size_t(g.size.x()) * g.size.y();
  for (std::size_t k = 0; k < slices.size(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      std::copy(slices[k].ptr<std::uint8_t>(j), slices[k].ptr<std::uint8_t>(j) + g.size.x(),
                volume.data() + k * plane + std::size_t(j) * g.size.x());
  return volume;
}

}  // namespace usvs
