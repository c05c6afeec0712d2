#include "usvs/Slicer.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "usvs/Pose.h"

namespace usvs {
namespace {

constexpr std::size_t kNoiseTableSize = std::size_t(1) << 20;

/** splitmix64: a fast, well-mixed step for the per-frame noise offset. */
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/** The interval [lo, hi] of u where lo_bound ≤ a + b·u < hi_bound; intersected into (ulo, uhi). */
void clipInterval(double a, double b, double hi_bound, double& ulo, double& uhi) {
  const double eps = 1e-6;
  if (std::abs(b) < 1e-12) {
    if (a < 0.0 || a >= hi_bound - eps) {
      ulo = 1.0;
      uhi = 0.0;
    }
    return;
  }
  double t0 = (0.0 - a) / b, t1 = (hi_bound - eps - a) / b;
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
    noise_.resize(kNoiseTableSize);
    for (auto& n : noise_) n = static_cast<std::int8_t>(std::clamp(std::lround(gauss(rng)), -127l, 127l));
  }
}

void Slicer::slice(const vpHomogeneousMatrix& wMp, BScan& out) const {
  if (out.pixels.rows != image_.height || out.pixels.cols != image_.width) out.pixels.create(image_.height, image_.width);
  out.geometry = image_;
  const VolumeGeometry& g = volume_.geometry();
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d wtp = toEigen(wMp.getTranslationVector());
  // Voxel coordinates q(u, v) = q00 + u·du + v·dv.
  const Eigen::Vector3d du = wRp.col(0).cwiseQuotient(g.spacing_m) * image_.pixel_m;
  const Eigen::Vector3d dv = wRp.col(1).cwiseQuotient(g.spacing_m) * image_.pixel_m;
  const Eigen::Vector3d q00 = g.toVoxel(wtp + wRp.col(0) * image_.x(0.0));
  const int n[3] = {g.size.x(), g.size.y(), g.size.z()};
  const std::size_t sy = std::size_t(n[0]), sz = std::size_t(n[0]) * n[1];
  const std::uint8_t* vol = volume_.data();

  for (int v = 0; v < image_.height; ++v) {
    std::uint8_t* row = out.pixels.ptr<std::uint8_t>(v);
    const Eigen::Vector3d q0 = q00 + dv * v;
    double ulo = 0.0, uhi = image_.width - 1.0;
    for (int a = 0; a < 3; ++a) clipInterval(q0(a), du(a), n[a] - 1.0, ulo, uhi);
    const int u_begin = std::max(0, int(std::ceil(ulo)));
    const int u_end = std::min(image_.width, int(std::floor(uhi)) + 1);
    std::fill(row, row + std::max(0, std::min(u_begin, image_.width)), 0);
    const float qx = float(q0.x()), qy = float(q0.y()), qz = float(q0.z());
    const float dx = float(du.x()), dy = float(du.y()), dz = float(du.z());
    for (int u = u_begin; u < u_end; ++u) {
      const float x = qx + dx * u, y = qy + dy * u, z = qz + dz * u;
      const int i = int(x), j = int(y), k = int(z);
      const float fx = x - i, fy = y - j, fz = z - k;
      const std::uint8_t* p = vol + (k * sz + j * sy + i);
      const float c00 = p[0] + fx * (p[1] - p[0]);
      const float c10 = p[sy] + fx * (p[sy + 1] - p[sy]);
      const float c01 = p[sz] + fx * (p[sz + 1] - p[sz]);
      const float c11 = p[sz + sy] + fx * (p[sz + sy + 1] - p[sz + sy]);
      const float c0 = c00 + fy * (c10 - c00);
      const float c1 = c01 + fy * (c11 - c01);
      row[u] = static_cast<std::uint8_t>(c0 + fz * (c1 - c0) + 0.5f);
    }
    std::fill(row + std::max(u_begin, u_end), row + image_.width, 0);
  }
}

void Slicer::acquire(const vpHomogeneousMatrix& wMp, BScan& out) {
  slice(wMp, out);
  if (noise_.empty()) return;
  std::size_t offset = splitmix64(state_) & (kNoiseTableSize - 1);
  for (int v = 0; v < out.pixels.rows; ++v) {
    std::uint8_t* row = out.pixels.ptr<std::uint8_t>(v);
    for (int u = 0; u < out.pixels.cols; ++u, offset = (offset + 1) & (kNoiseTableSize - 1)) {
      if (row[u] == 0) continue;  // outside the volume stays black
      row[u] = static_cast<std::uint8_t>(std::clamp(int(row[u]) + noise_[offset], 0, 255));
    }
  }
}

BScan Slicer::acquire(const vpHomogeneousMatrix& wMp) {
  BScan out(image_);
  acquire(wMp, out);
  return out;
}

}  // namespace usvs
