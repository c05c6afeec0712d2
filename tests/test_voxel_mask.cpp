// VoxelMask: the bit-packed closing against a voxel-by-voxel one on a random grid.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "usvs/VoxelMask.h"

using namespace usvs;

namespace {

/** Whether any voxel of the cube of half-side r around (i, j, k) is set in \p m (outside: \p outside). */
bool anyInCube(const std::vector<char>& m, const Eigen::Vector3i& n, int i, int j, int k, int r, bool outside) {
  for (int c = k - r; c <= k + r; ++c)
    for (int b = j - r; b <= j + r; ++b)
      for (int a = i - r; a <= i + r; ++a) {
        const bool in = a >= 0 && b >= 0 && c >= 0 && a < n.x() && b < n.y() && c < n.z();
        if (in ? m[(std::size_t(c) * n.y() + b) * n.x() + a] != 0 : outside) return true;
      }
  return false;
}

}  // namespace

TEST(VoxelMask, ClosesByACubeAsTheVoxelByVoxelDefinitionDoes) {
  // 131 voxels along i: rows of three words, the last one partly padding.
  const Eigen::Vector3i n(131, 17, 13);
  std::mt19937 random(7);
  std::bernoulli_distribution sparse(0.04);
  std::vector<char> m(std::size_t(n.prod()));
  VoxelMask mask(n);
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        if (sparse(random)) {
          m[(std::size_t(k) * n.y() + j) * n.x() + i] = 1;
          mask.set(i, j, k);
        }
  const int r = 2;
  std::vector<char> dilated(m.size()), closed(m.size());
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        dilated[(std::size_t(k) * n.y() + j) * n.x() + i] = anyInCube(m, n, i, j, k, r, false);
  // Erosion: set where no voxel of the cube is clear (outside counts as set).
  std::vector<char> holes(m.size());
  for (std::size_t q = 0; q < m.size(); ++q) holes[q] = !dilated[q];
  std::size_t set = 0;
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const std::size_t q = (std::size_t(k) * n.y() + j) * n.x() + i;
        closed[q] = !anyInCube(holes, n, i, j, k, r, false);
        set += closed[q] != 0;
      }
  mask.close(r);
  ASSERT_GT(set, m.size() / 4);
  ASSERT_LT(set, m.size());
  EXPECT_EQ(mask.count(), set);
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i)
        ASSERT_EQ(mask.test(i, j, k), closed[(std::size_t(k) * n.y() + j) * n.x() + i] != 0)
            << i << " " << j << " " << k;
}

TEST(VoxelMask, CountsAndClearsSingleVoxels) {
  VoxelMask mask({64, 2, 2});
  mask.set(63, 1, 1);
  mask.set(0, 0, 0);
  EXPECT_EQ(mask.count(), 2u);
  EXPECT_TRUE(mask.test(63, 1, 1));
  EXPECT_FALSE(mask.test(62, 1, 1));
  mask.clear(63, 1, 1);
  EXPECT_EQ(mask.count(), 1u);
  EXPECT_DOUBLE_EQ(VoxelMask::bytesPerVoxel(64), 0.125);
  EXPECT_DOUBLE_EQ(VoxelMask::bytesPerVoxel(65), 16.0 / 65);
}
