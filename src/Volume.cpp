#include "usvs/Volume.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace usvs {

Volume::Volume(const VolumeGeometry& geometry) : geometry_(geometry), data_(geometry.voxelCount(), 0) {}

Volume::Volume(const VolumeGeometry& geometry, std::vector<std::uint8_t> voxels)
    : geometry_(geometry), data_(std::move(voxels)) {
  if (data_.size() != geometry_.voxelCount())
    throw std::invalid_argument("Volume: " + std::to_string(data_.size()) + " voxels for a grid of " +
                                std::to_string(geometry_.voxelCount()));
}

float Volume::sampleVoxel(const Eigen::Vector3d& q) const {
  const Eigen::Vector3i& n = geometry_.size;
  const double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
  const int i = int(fx), j = int(fy), k = int(fz);
  if (i < 0 || j < 0 || k < 0 || i + 1 >= n.x() || j + 1 >= n.y() || k + 1 >= n.z()) return 0.f;
  const float dx = float(q.x() - fx), dy = float(q.y() - fy), dz = float(q.z() - fz);
  const std::size_t sy = n.x(), sz = std::size_t(n.x()) * n.y();
  const std::uint8_t* p = data_.data() + index(i, j, k);
  const float c00 = p[0] + dx * (p[1] - p[0]);
  const float c10 = p[sy] + dx * (p[sy + 1] - p[sy]);
  const float c01 = p[sz] + dx * (p[sz + 1] - p[sz]);
  const float c11 = p[sz + sy] + dx * (p[sz + sy + 1] - p[sz + sy]);
  const float c0 = c00 + dy * (c10 - c00);
  const float c1 = c01 + dy * (c11 - c01);
  return c0 + dz * (c1 - c0);
}

}  // namespace usvs
