#include "usvs/VoxelMask.h"

#include <algorithm>
#include <bitset>

namespace usvs {

VoxelMask::VoxelMask(const Eigen::Vector3i& size)
    : size_(size),
      row_words_((size.x() + 63) / 64),
      bits_(std::size_t(row_words_) * std::size_t(size.y()) * std::size_t(size.z()), 0) {}

double VoxelMask::bytesPerVoxel(int nx) { return 8.0 * ((nx + 63) / 64) / nx; }

std::size_t VoxelMask::count() const {
  std::size_t n = 0;
  for (const std::uint64_t w : bits_) n += std::bitset<64>(w).count();
  return n;
}

void VoxelMask::dilateByOne(int axis) {
  const std::size_t words = std::size_t(row_words_);
  if (axis == 0) {
    // Within each row: a bit spreads to its neighbours, carried across word boundaries.
    const std::uint64_t last = size_.x() % 64 ? (std::uint64_t(1) << (size_.x() % 64)) - 1 : ~std::uint64_t(0);
    for (std::size_t at = 0; at < bits_.size(); at += words) {
      std::uint64_t* w = bits_.data() + at;
      std::uint64_t before = 0;  // the original of the previous word
      for (std::size_t e = 0; e < words; ++e) {
        const std::uint64_t self = w[e], next = e + 1 < words ? w[e + 1] : 0;
        w[e] = self | (self << 1) | (self >> 1) | (before >> 63) | (next << 63);
        before = self;
      }
      w[words - 1] &= last;
    }
    return;
  }
  // Along j (rows of a plane) or k (planes): a line of words ORs in its neighbours; the
  // original of the line before is kept aside, since it is overwritten first.
  const std::size_t line = axis == 1 ? words : words * std::size_t(size_.y());
  const std::size_t lines = std::size_t(axis == 1 ? size_.y() : size_.z());
  const std::size_t block = line * lines;
  std::vector<std::uint64_t> before(line), self(line);
  for (std::size_t o = 0; o < bits_.size(); o += block) {
    std::fill(before.begin(), before.end(), 0);
    for (std::size_t t = 0; t < lines; ++t) {
      std::uint64_t* w = bits_.data() + o + t * line;
      std::copy(w, w + line, self.begin());
      const std::uint64_t* next = t + 1 < lines ? w + line : nullptr;
      for (std::size_t e = 0; e < line; ++e) w[e] = self[e] | before[e] | (next ? next[e] : 0);
      before.swap(self);
    }
  }
}

void VoxelMask::invert() {
  const std::uint64_t last = size_.x() % 64 ? (std::uint64_t(1) << (size_.x() % 64)) - 1 : ~std::uint64_t(0);
  const std::size_t words = std::size_t(row_words_);
  for (std::size_t at = 0; at < bits_.size(); at += words) {
    for (std::size_t e = 0; e < words; ++e) bits_[at + e] = ~bits_[at + e];
    bits_[at + words - 1] &= last;
  }
}

void VoxelMask::close(int r) {
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < r; ++s) dilateByOne(a);
  invert();
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < r; ++s) dilateByOne(a);
  invert();
}

}  // namespace usvs
