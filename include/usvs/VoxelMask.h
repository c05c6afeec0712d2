#pragma once
/** \file VoxelMask.h
 *  One bit per voxel of a grid (i fastest), each row of i padded to whole 64-bit words: the
 *  region masks of a reconstruction at 1/8 byte per voxel, closed in place. */
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace usvs {

class VoxelMask {
 public:
  /** An empty (all clear) mask of a grid of \p size voxels. */
  explicit VoxelMask(const Eigen::Vector3i& size);

  /** Bytes per voxel of a mask of rows \p nx long (the padding of a row included). */
  static double bytesPerVoxel(int nx);

  bool test(int i, int j, int k) const { return (row(j, k)[i >> 6] >> (i & 63)) & 1u; }
  void set(int i, int j, int k) { row(j, k)[i >> 6] |= std::uint64_t(1) << (i & 63); }
  void clear(int i, int j, int k) { row(j, k)[i >> 6] &= ~(std::uint64_t(1) << (i & 63)); }

  /** The words of row (j, k): voxel i is bit i % 64 of word i / 64; bits past size.x() are 0. */
  const std::uint64_t* row(int j, int k) const { return bits_.data() + rowOffset(j, k); }
  std::uint64_t* row(int j, int k) { return bits_.data() + rowOffset(j, k); }
  int rowWords() const { return row_words_; }

  /** The number of set voxels. */
  std::size_t count() const;

  /** The morphological closing by a cube of side 2r + 1: dilation, then erosion, where the
   *  grid's outside counts as clear for the dilation and as set for the erosion (the border is
   *  not eaten). In place: a cube is three segments, each one r dilations by one voxel. */
  void close(int r);

 private:
  std::size_t rowOffset(int j, int k) const { return (std::size_t(k) * size_.y() + std::size_t(j)) * row_words_; }
  /** Sets every voxel within one step along \p axis of a set voxel (outside: clear). */
  void dilateByOne(int axis);
  /** Complements every voxel of the grid (the padding stays clear). */
  void invert();

  Eigen::Vector3i size_;
  int row_words_;
  std::vector<std::uint64_t> bits_;
};

}  // namespace usvs
