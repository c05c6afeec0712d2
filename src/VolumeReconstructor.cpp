#include "usvs/VolumeReconstructor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "usvs/Error.h"
#include "usvs/VolumeIO.h"

namespace usvs {
namespace {

/** Bytes per voxel while reconstructing, at the peak: Σ w·g and Σ w (floats) and the filled mask. */
constexpr double kBytesPerVoxel = 4 + 4 + 1;

/** Whether any voxel within \p r steps along \p axis is set (outside the grid: not set).
 *  Along x by running counts per row; along y and z by OR-ing whole rows or planes, so that
 *  memory is read in order. */
std::vector<std::uint8_t> dilateAlong(const std::vector<std::uint8_t>& in, const Eigen::Vector3i& n, int axis, int r) {
  std::vector<std::uint8_t> out(in.size(), 0);
  const int len = n(axis);
  if (axis == 0) {
    std::vector<int> prefix(std::size_t(len) + 1);
    for (std::size_t base = 0; base < in.size(); base += std::size_t(len)) {
      for (int t = 0; t < len; ++t) prefix[std::size_t(t) + 1] = prefix[std::size_t(t)] + (in[base + t] != 0);
      for (int t = 0; t < len; ++t)
        out[base + t] = prefix[std::size_t(std::min(len, t + r + 1))] > prefix[std::size_t(std::max(0, t - r))];
    }
    return out;
  }
  const std::size_t inner = axis == 1 ? std::size_t(n.x()) : std::size_t(n.x()) * n.y();
  const std::size_t block = inner * std::size_t(len);
  for (std::size_t o = 0; o < in.size(); o += block)
    for (int t = 0; t < len; ++t) {
      std::uint8_t* dst = out.data() + o + std::size_t(t) * inner;
      for (int d = std::max(0, t - r); d <= std::min(len - 1, t + r); ++d) {
        const std::uint8_t* src = in.data() + o + std::size_t(d) * inner;
        for (std::size_t e = 0; e < inner; ++e) dst[e] |= src[e];
      }
    }
  return out;
}

/** The morphological closing of \p mask by a cube of side 2r + 1 (the grid's outside counts
 *  as set for the erosion, so that the border is not eaten). */
std::vector<std::uint8_t> closing(const std::vector<std::uint8_t>& mask, const Eigen::Vector3i& n, int r) {
  std::vector<std::uint8_t> m = mask;
  for (int a = 0; a < 3; ++a) m = dilateAlong(m, n, a, r);
  for (auto& x : m) x = !x;
  for (int a = 0; a < 3; ++a) m = dilateAlong(m, n, a, r);
  for (auto& x : m) x = !x;
  return m;
}

}  // namespace

std::string reconstructionSummary(const VolumeGeometry& g, const ReconstructionReport& r) {
  std::ostringstream os;
  os.precision(3);
  os << "reconstructed " << g.size.x() << "×" << g.size.y() << "×" << g.size.z() << " voxels of "
     << g.spacing_m.x() * 1e3 << " mm from " << r.frames_used << " frames (" << r.frames_skipped
     << " skipped: transform status not OK); holes: " << 100 * r.hole_fraction_before << " % of the " << r.swept_voxels
     << " swept voxels before filling, " << 100 * r.hole_fraction << " % after";
  return os.str();
}

double sequencePixelSize(const TrackedSequence& sequence) {
  std::vector<double> sizes;
  for (const TrackedFrame& f : sequence.frames)
    if (f.valid) sizes.push_back(0.5 * (f.rMi.block<3, 1>(0, 0).norm() + f.rMi.block<3, 1>(0, 1).norm()) * 1e-3);
  if (sizes.empty()) return 0;
  std::nth_element(sizes.begin(), sizes.begin() + sizes.size() / 2, sizes.end());
  return sizes[sizes.size() / 2];
}

Volume reconstructVolume(const TrackedSequence& seq, const ReconstructionOptions& options, const std::string& source,
                         ReconstructionReport* report) {
  const double s_mm = options.spacing_m.value_or(sequencePixelSize(seq)) * 1e3;
  if (!(s_mm > 0) || !std::isfinite(s_mm))
    throw InputError(source, "a positive voxel size (the frames' pixel size, or --spacing-mm)", std::to_string(s_mm));
  // The valid frames' bounding box in the reference frame [mm].
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const TrackedFrame& f : seq.frames) {
    if (!f.valid) continue;
    for (const double u : {0.0, seq.width - 1.0})
      for (const double v : {0.0, seq.height - 1.0}) {
        const Eigen::Vector3d p = (f.rMi * Eigen::Vector4d(u, v, 0, 1)).head<3>();
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
  }
  VolumeGeometry g;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil((hi(a) - lo(a)) / s_mm) + 2;  // one more for the trilinear weights' far side
    if (!(cells < 1e6))
      throw InputError(source, "a sweep a grid can hold", std::to_string(cells) + " voxels along an axis");
    g.size(a) = int(cells);
  }
  g.spacing_m = Eigen::Vector3d::Constant(s_mm * 1e-3);
  g.origin_m = lo * 1e-3;
  checkVolumeSize(g, options.max_bytes, source, kBytesPerVoxel);
  const std::size_t count = g.voxelCount();
  const Eigen::Vector3i& n = g.size;
  const std::size_t sy = std::size_t(n.x()), sz = std::size_t(n.x()) * n.y();
  std::vector<float> sum(count, 0.f), weight(count, 0.f);
  ReconstructionReport r;
  for (std::size_t k = 0; k < seq.frames.size(); ++k) {
    const TrackedFrame& f = seq.frames[k];
    if (!f.valid) {
      ++r.frames_skipped;
      continue;
    }
    ++r.frames_used;
    // Voxel coordinates of pixel (u, v): q0 + u·du + v·dv.
    const Eigen::Vector3d du = f.rMi.block<3, 1>(0, 0) / s_mm, dv = f.rMi.block<3, 1>(0, 1) / s_mm;
    const Eigen::Vector3d q0 = (f.rMi.block<3, 1>(0, 3) - lo) / s_mm;
    const std::uint8_t* pixels = seq.frame(k);
    for (int v = 0; v < seq.height; ++v) {
      const Eigen::Vector3d row = q0 + dv * v;
      for (int u = 0; u < seq.width; ++u) {
        const Eigen::Vector3d q = row + du * u;
        const float grey = pixels[std::size_t(v) * seq.width + u];
        if (options.splat == SplatKind::nearest) {
          const long i = std::lround(q.x()), j = std::lround(q.y()), l = std::lround(q.z());
          if (i < 0 || j < 0 || l < 0 || i >= n.x() || j >= n.y() || l >= n.z()) continue;
          const std::size_t at = std::size_t(l) * sz + std::size_t(j) * sy + std::size_t(i);
          sum[at] += grey;
          weight[at] += 1.f;
          continue;
        }
        const double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
        const int i = int(fx), j = int(fy), l = int(fz);
        if (i < 0 || j < 0 || l < 0 || i + 1 >= n.x() || j + 1 >= n.y() || l + 1 >= n.z()) continue;
        const float ax = float(q.x() - fx), ay = float(q.y() - fy), az = float(q.z() - fz);
        const std::size_t at = std::size_t(l) * sz + std::size_t(j) * sy + std::size_t(i);
        const float wx[2] = {1 - ax, ax}, wy[2] = {1 - ay, ay}, wz[2] = {1 - az, az};
        for (int c = 0; c < 8; ++c) {
          const float w = wx[c & 1] * wy[(c >> 1) & 1] * wz[c >> 2];
          const std::size_t q8 = at + std::size_t(c & 1) + ((c >> 1) & 1) * sy + (c >> 2) * sz;
          sum[q8] += w * grey;
          weight[q8] += w;
        }
      }
    }
  }
  // Normalise; the sweep's region; the holes in it, filled pass by pass from their filled
  // neighbours (each pass reads the previous one's values).
  // Each work array is released as soon as it has served, to bound the peak memory.
  std::vector<std::uint8_t> filled(count);
  std::vector<float>& value = sum;
  for (std::size_t q = 0; q < count; ++q) {
    filled[q] = weight[q] > 0.f;
    value[q] = filled[q] ? sum[q] / weight[q] : 0.f;
  }
  std::vector<float>().swap(weight);
  std::vector<std::size_t> holes;
  {
    const std::vector<std::uint8_t> region = closing(filled, n, options.fill_radius);
    for (std::size_t q = 0; q < count; ++q) {
      r.swept_voxels += region[q];
      if (region[q] && !filled[q]) holes.push_back(q);
    }
  }
  r.hole_fraction_before = r.swept_voxels ? double(holes.size()) / double(r.swept_voxels) : 0.0;
  std::vector<std::pair<std::size_t, float>> found;
  for (int pass = 0; pass <= 2 * options.fill_radius + 1 && !holes.empty(); ++pass) {
    found.clear();
    std::vector<std::size_t> left;
    for (const std::size_t q : holes) {
      const int i = int(q % sy), j = int((q / sy) % std::size_t(n.y())), l = int(q / sz);
      float total = 0.f;
      int neighbours = 0;
      for (int dl = -1; dl <= 1; ++dl)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int a = i + di, b = j + dj, c = l + dl;
            if (a < 0 || b < 0 || c < 0 || a >= n.x() || b >= n.y() || c >= n.z()) continue;
            const std::size_t p = std::size_t(c) * sz + std::size_t(b) * sy + std::size_t(a);
            if (filled[p]) total += value[p], ++neighbours;
          }
      if (neighbours)
        found.emplace_back(q, total / float(neighbours));
      else
        left.push_back(q);
    }
    for (const auto& [q, v] : found) value[q] = v, filled[q] = 1;
    holes.swap(left);
  }
  r.hole_fraction = r.swept_voxels ? double(holes.size()) / double(r.swept_voxels) : 0.0;
  std::vector<std::uint8_t>& grey = filled;  // each voxel's grey replaces its flag, in place
  for (std::size_t q = 0; q < count; ++q)
    grey[q] = filled[q] ? std::uint8_t(std::min(255l, std::lround(value[q]))) : std::uint8_t(0);
  if (report) *report = r;
  return Volume(g, std::move(grey));
}

}  // namespace usvs
