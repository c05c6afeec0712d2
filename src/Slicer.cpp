#include "usvs/Slicer.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "usvs/Pose.h"

namespace usvs {
namespace {

constexpr std::size_t kNoiseTableSize = std::size_t(1) << 20;
constexpr double kOne = 65536.0;  // 16.16 fixed point

/** splitmix64: a fast, well-mixed step for the per-frame noise offset. */
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/** Narrows [ulo, uhi] to the u where eps ≤ a + b·u ≤ hi_bound − eps. */
void clipInterval(double a, double b, double hi_bound, double& ulo, double& uhi) {
  const double eps = 0.01;  // voxels: covers the fixed-point drift along a row (< 0.004)
  if (std::abs(b) < 1e-12) {
    if (a < eps || a >= hi_bound - eps) {
      ulo = 1.0;
      uhi = 0.0;
    }
    return;
  }
  double t0 = (eps - a) / b, t1 = (hi_bound - eps - a) / b;
  if (t0 > t1) std::swap(t0, t1);
  ulo = std::max(ulo, t0);
  uhi = std::min(uhi, t1);
}

}  // namespace

Slicer::Slicer(const Volume& volume, const ImageGeometry& image, double frame_noise_gray, std::uint64_t seed)
    : volume_(volume), image_(image), state_(seed ^ 0x5DEECE66Dull) {
  if (frame_noise_gray > 0.0) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> gauss(0.0, frame_noise_gray);
    noise_.resize(std::max(kNoiseTableSize, 4 * std::size_t(image.width) * image.height));
    for (auto& n : noise_) n = static_cast<std::int8_t>(std::clamp(std::lround(gauss(rng)), -127l, 127l));
  }
}

void Slicer::slice(const vpHomogeneousMatrix& wMp, BScan& out) const {
  if (out.pixels.rows != image_.height || out.pixels.cols != image_.width)
    out.pixels.create(image_.height, image_.width);
  out.geometry = image_;
  const VolumeGeometry& g = volume_.geometry();
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d wtp = toEigen(wMp.getTranslationVector());
  // Voxel coordinates q(u, v) = q00 + u·du + v·dv.
  const Eigen::Vector3d du = g.toVoxelStep(wRp.col(0)) * image_.pixel_m;
  const Eigen::Vector3d dv = g.toVoxelStep(wRp.col(1)) * image_.pixel_m;
  const Eigen::Vector3d q00 = g.toVoxel(wtp + wRp.col(0) * image_.x(0.0));
  const int n[3] = {g.size.x(), g.size.y(), g.size.z()};
  const std::size_t sy = std::size_t(n[0]), sz = std::size_t(n[0]) * n[1];
  const std::uint8_t* vol = volume_.data();
  // Row v's voxel offsets and weights are planned one row ahead, and the planned row's
  // voxels prefetched, so that the gathers of a tilted plane (which crosses many z
  // slices per row) do not wait on memory one cache line at a time.
  struct RowPlan {
    int u_begin = 0, u_end = 0;
    std::vector<std::int32_t> offset, wx, wy, wz;
  };
  RowPlan plans[2];
  for (RowPlan& p : plans)
    p.offset.resize(image_.width), p.wx.resize(image_.width), p.wy.resize(image_.width), p.wz.resize(image_.width);
  const std::int32_t DX = std::int32_t(std::lround(du.x() * kOne)), DY = std::int32_t(std::lround(du.y() * kOne)),
                     DZ = std::int32_t(std::lround(du.z() * kOne));
  auto plan = [&](int v, RowPlan& p) {
    const Eigen::Vector3d q0 = q00 + dv * v;
    double ulo = 0.0, uhi = image_.width - 1.0;
    for (int a = 0; a < 3; ++a) clipInterval(q0(a), du(a), n[a] - 1.0, ulo, uhi);
    // The columns [u_begin, u_end) inside the volume; empty when the row misses it.
    const bool hits = ulo <= uhi;
    p.u_begin = hits ? std::clamp(int(std::ceil(ulo)), 0, image_.width) : image_.width;
    p.u_end = hits ? std::clamp(int(std::floor(uhi)) + 1, p.u_begin, image_.width) : image_.width;
    // 16.16 fixed point along the row, 12-bit interpolation weights (vectorisable).
    std::int32_t X = std::int32_t(std::lround((q0.x() + du.x() * p.u_begin) * kOne));
    std::int32_t Y = std::int32_t(std::lround((q0.y() + du.y() * p.u_begin) * kOne));
    std::int32_t Z = std::int32_t(std::lround((q0.z() + du.z() * p.u_begin) * kOne));
    const int count = p.u_end - p.u_begin;
    for (int n = 0; n < count; ++n, X += DX, Y += DY, Z += DZ) {
      p.offset[n] = (Z >> 16) * std::int32_t(sz) + (Y >> 16) * std::int32_t(sy) + (X >> 16);
      p.wx[n] = (X & 0xFFFF) >> 4;
      p.wy[n] = (Y & 0xFFFF) >> 4;
      p.wz[n] = (Z & 0xFFFF) >> 4;
    }
    for (int n = 0; n < count; n += 2) {
      const std::uint8_t* q = vol + p.offset[n];
      __builtin_prefetch(q);
      __builtin_prefetch(q + sy);
      __builtin_prefetch(q + sz);
      __builtin_prefetch(q + sz + sy);
    }
  };

  plan(0, plans[0]);
  for (int v = 0; v < image_.height; ++v) {
    const RowPlan& p = plans[v & 1];
    if (v + 1 < image_.height) plan(v + 1, plans[(v + 1) & 1]);
    std::uint8_t* row = out.pixels.ptr<std::uint8_t>(v);
    std::fill(row, row + p.u_begin, 0);
    const int count = p.u_end - p.u_begin;
    for (int n = 0; n < count; ++n) {
      const std::uint8_t* q = vol + p.offset[n];
      const std::int32_t fx = p.wx[n], fy = p.wy[n], fz = p.wz[n];
      const std::int32_t c00 = (q[0] << 12) + fx * (q[1] - q[0]);
      const std::int32_t c10 = (q[sy] << 12) + fx * (q[sy + 1] - q[sy]);
      const std::int32_t c01 = (q[sz] << 12) + fx * (q[sz + 1] - q[sz]);
      const std::int32_t c11 = (q[sz + sy] << 12) + fx * (q[sz + sy + 1] - q[sz + sy]);
      // c·· < 2^20 and weights < 2^12: the second and third blends need 64-bit products.
      const std::int64_t c0 = c00 + ((std::int64_t(fy) * (c10 - c00)) >> 12);
      const std::int64_t c1 = c01 + ((std::int64_t(fy) * (c11 - c01)) >> 12);
      row[p.u_begin + n] = static_cast<std::uint8_t>((c0 + ((std::int64_t(fz) * (c1 - c0)) >> 12) + 2048) >> 12);
    }
    std::fill(row + p.u_end, row + image_.width, 0);
  }
}

void Slicer::acquire(const vpHomogeneousMatrix& wMp, BScan& out) {
  slice(wMp, out);
  if (noise_.empty()) return;
  // This frame's noise: a contiguous stretch of the table from a random offset.
  const std::size_t pixels = std::size_t(out.pixels.rows) * out.pixels.cols;
  const std::size_t span = noise_.size() > pixels ? noise_.size() - pixels : 1;
  const std::int8_t* n = noise_.data() + splitmix64(state_) % span;
  const int rows = out.pixels.rows, cols = out.pixels.cols;
  for (int v = 0; v < rows; ++v, n += cols) {
    std::uint8_t* __restrict row = out.pixels.ptr<std::uint8_t>(v);
    const std::int8_t* __restrict noise = n;
    for (int u = 0; u < cols; ++u) {  // branch-free, so that it vectorises
      std::int16_t g = std::int16_t(row[u] + noise[u]);
      g = g < 0 ? std::int16_t(0) : g;
      g = g > 255 ? std::int16_t(255) : g;
      row[u] = row[u] != 0 ? std::uint8_t(g) : std::uint8_t(0);  // outside the volume stays black
    }
  }
}

BScan Slicer::acquire(const vpHomogeneousMatrix& wMp) {
  BScan out(image_);
  acquire(wMp, out);
  return out;
}

}  // namespace usvs
