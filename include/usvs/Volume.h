#pragma once
/** \file Volume.h
 *  A 3D B-mode volume: 8-bit voxels on a regular grid, with its geometry in the world frame. */
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace usvs {

/** Grid geometry of a volume, as ITK's images have it. Voxel (i, j, k) has its centre at the
 *  world point origin + D·(i·sx, j·sy, k·sz) [m], D = direction (orthonormal; its columns are
 *  the world directions of the grid axes i, j, k); i runs fastest in memory (MetaImage order). */
struct VolumeGeometry {
  Eigen::Vector3i size = Eigen::Vector3i::Zero();           ///< voxels along the grid axes i, j, k
  Eigen::Vector3d spacing_m = Eigen::Vector3d::Ones();      ///< voxel size [m]
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();       ///< centre of voxel (0, 0, 0) [m]
  Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();  ///< D: grid axes in the world frame

  std::size_t voxelCount() const { return std::size_t(size.x()) * size.y() * size.z(); }
  /** Continuous voxel coordinates of a world point: q = (Dᵀ·(wP − origin)) ./ spacing. */
  Eigen::Vector3d toVoxel(const Eigen::Vector3d& wP) const {
    return (direction.transpose() * (wP - origin_m)).cwiseQuotient(spacing_m);
  }
  /** World point [m] of continuous voxel coordinates. */
  Eigen::Vector3d toWorld(const Eigen::Vector3d& q) const { return origin_m + direction * q.cwiseProduct(spacing_m); }
  /** The voxel-coordinate step of a world displacement d [m]: (Dᵀ·d) ./ spacing. */
  Eigen::Vector3d toVoxelStep(const Eigen::Vector3d& d) const {
    return (direction.transpose() * d).cwiseQuotient(spacing_m);
  }
  bool operator==(const VolumeGeometry& o) const {
    return size == o.size && spacing_m == o.spacing_m && origin_m == o.origin_m && direction == o.direction;
  }
};

/** An 8-bit B-mode volume (log-compressed echo amplitude, 0 outside the scanned region). */
class Volume {
 public:
  Volume() = default;
  /** A zero volume of the given geometry. */
  explicit Volume(const VolumeGeometry& geometry);
  /** A volume of the given geometry holding \p voxels (geometry.voxelCount() of them, i fastest). */
  Volume(const VolumeGeometry& geometry, std::vector<std::uint8_t> voxels);

  const VolumeGeometry& geometry() const { return geometry_; }
  const std::uint8_t* data() const { return data_.data(); }
  std::uint8_t* data() { return data_.data(); }
  std::uint8_t at(int i, int j, int k) const { return data_[index(i, j, k)]; }
  std::uint8_t& at(int i, int j, int k) { return data_[index(i, j, k)]; }
  std::size_t index(int i, int j, int k) const {
    return (std::size_t(k) * geometry_.size.y() + j) * geometry_.size.x() + i;
  }
  /** Trilinear interpolation at continuous voxel coordinates q; 0 outside the grid. */
  float sampleVoxel(const Eigen::Vector3d& q) const;
  /** Trilinear interpolation at a world point [m]; 0 outside the volume. */
  float sample(const Eigen::Vector3d& wP) const { return sampleVoxel(geometry_.toVoxel(wP)); }

 private:
  VolumeGeometry geometry_;
  std::vector<std::uint8_t> data_;
};

}  // namespace usvs
