#include "usvs/VolumeReconstructor.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <new>
#include <sstream>
#include <thread>

#include "usvs/Error.h"
#include "usvs/FixedPointMean.h"
#include "usvs/VolumeIO.h"
#include "usvs/VoxelMask.h"

namespace usvs {
namespace {

/** Bytes per voxel while reconstructing, at the peak: the mean and the weight (16 bits each,
 *  FixedPointMean) and the region mask (one bit, rows padded to whole words). The 8-bit output
 *  is made once the mask and the weights are released, beside the means (3 bytes per voxel). */
double bytesPerVoxel(int nx) { return 2 + 2 + VoxelMask::bytesPerVoxel(nx); }

/** \p count zeros of T that take memory only where written: calloc takes a block this large
 *  fresh from the system (an anonymous mapping, zero by definition) and, in glibc, does not
 *  touch it, so that the voxels of the bounding box the sweep never reaches cost nothing. */
template <class T>
std::unique_ptr<T[], void (*)(void*)> zeros(std::size_t count) {
  std::unique_ptr<T[], void (*)(void*)> p(static_cast<T*>(std::calloc(std::max<std::size_t>(count, 1), sizeof(T))),
                                          &std::free);
  if (!p) throw std::bad_alloc();
  return p;
}

/** The grid being filled: its size, strides, and the running means and weights of its voxels. */
struct Accumulator {
  Eigen::Vector3i n;
  std::size_t sy, sz, count;
  std::unique_ptr<std::uint16_t[], void (*)(void*)> mean, weight;

  explicit Accumulator(const Eigen::Vector3i& size)
      : n(size),
        sy(std::size_t(size.x())),
        sz(std::size_t(size.x()) * std::size_t(size.y())),
        count(sz * std::size_t(size.z())),
        mean(zeros<std::uint16_t>(count)),
        weight(zeros<std::uint16_t>(count)) {}
  std::size_t index(int i, int j, int l) const { return std::size_t(l) * sz + std::size_t(j) * sy + std::size_t(i); }
};

/** The pixels of one row that fall one after the other into the same grid cell (the voxel,
 *  nearest; the 8 voxels around, trilinear), their weights and weighted greys summed per
 *  voxel: each voxel takes one addition per run rather than one per pixel. A run ends where
 *  the cell changes, at the end of the row, or at kMaxPixels (Σr ≤ 65280). */
struct CellRun {
  static constexpr int kMaxPixels = 255;
  int pixels = 0;
  int i = 0, j = 0, l = 0;
  std::uint32_t r[8] = {}, s[8] = {};  ///< per voxel of the cell: Σ r_k, Σ r_k·256·g_k

  bool continues(int ci, int cj, int cl) const {
    return pixels && pixels < kMaxPixels && ci == i && cj == j && cl == l;
  }
  void add(int c, std::uint32_t w, std::uint32_t grey) { r[c] += w, s[c] += w * FixedPointMean::kOne * grey; }
  /** Adds the run's voxels in the planes [k_begin, k_end) to \p acc; the run is empty after. */
  template <class Acc>
  void flush(Acc& acc, int k_begin, int k_end) {
    for (int c = 0; c < 8 && pixels; ++c) {
      const int cz = l + (c >> 2);
      if (r[c] && cz >= k_begin && cz < k_end) {
        const std::size_t at = acc.index(i + (c & 1), j + ((c >> 1) & 1), cz);
        FixedPointMean::addSum(acc.mean[at], acc.weight[at], r[c], s[c]);
      }
      r[c] = s[c] = 0;
    }
    pixels = 0;
  }
};

/** Columns ahead whose cell is fetched into the cache when a run starts: the accumulator is
 *  read in no order a prefetcher would guess, and each voxel is visited once a frame or so. */
constexpr int kAhead = 8;

/** Asks the processor to fetch the 8 voxels of the cell at voxel coordinates \p q (no effect
 *  on the result; outside the grid, nothing). */
void prefetchCell(const Accumulator& acc, const Eigen::Vector3d& q) {
  if (!(q.minCoeff() >= 0) || !(q.x() + 1 < acc.n.x()) || !(q.y() + 1 < acc.n.y()) || !(q.z() + 1 < acc.n.z())) return;
  const int i = int(q.x()), j = int(q.y()), l = int(q.z());
  for (int c = 0; c < 4; ++c) {
    const std::size_t at = acc.index(i, j + (c & 1), l + (c >> 1));
    __builtin_prefetch(acc.mean.get() + at, 1);
    __builtin_prefetch(acc.weight.get() + at, 1);
  }
}

/** The pixels of the valid frames splatted into the planes k ∈ [k_begin, k_end) of \p acc, in
 *  frame, row and column order, a run of pixels in one cell at once (CellRun). Each voxel's
 *  sequence of additions is the same whatever the planes' split among threads (a pixel's voxel
 *  coordinates are computed the same way by every one, and a thread whose planes a cell
 *  touches reads every pixel of the cell's runs), so that the result is bit-identical for any
 *  number of threads. */
void splatPlanes(const TrackedSequence& seq, SplatKind splat, const Eigen::Vector3d& lo, double s_mm, int k_begin,
                 int k_end, Accumulator& acc) {
  const Eigen::Vector3i& n = acc.n;
  // The planes a pixel at voxel z-coordinate z touches: round(z) (nearest), floor(z) and
  // floor(z) + 1 (trilinear); rows are searched for the pixels with z in [z_min, z_max].
  const double z_min = k_begin - 1.0, z_max = k_end;
  CellRun run;
  for (std::size_t k = 0; k < seq.frames.size(); ++k) {
    const TrackedFrame& f = seq.frames[k];
    if (!f.valid) continue;
    // Voxel coordinates of pixel (u, v): q0 + u·du + v·dv.
    const Eigen::Vector3d du = f.rMi.block<3, 1>(0, 0) / s_mm, dv = f.rMi.block<3, 1>(0, 1) / s_mm;
    const Eigen::Vector3d q0 = (f.rMi.block<3, 1>(0, 3) - lo) / s_mm;
    const std::uint8_t* pixels = seq.frame(k);
    for (int v = 0; v < seq.height; ++v) {
      const Eigen::Vector3d row = q0 + dv * v;
      // The columns whose z may fall in [z_min, z_max] (one column of margin either side).
      int u_begin = 0, u_end = seq.width;
      if (du.z() != 0) {
        const double a = (z_min - row.z()) / du.z(), b = (z_max - row.z()) / du.z();
        u_begin = int(std::clamp(std::floor(std::min(a, b)) - 1, 0.0, double(seq.width)));
        u_end = int(std::clamp(std::ceil(std::max(a, b)) + 2, 0.0, double(seq.width)));
      } else if (row.z() < z_min || row.z() > z_max) {
        continue;
      }
      for (int u = u_begin; u < u_end; ++u) {
        // Every pixel lies in the bounding box (q ≥ 0): the clamp undoes the rounding that
        // would put a corner of the box just outside and drop it.
        const Eigen::Vector3d q = (row + du * u).cwiseMax(0.0);
        const std::uint32_t grey = pixels[std::size_t(v) * seq.width + u];
        if (splat == SplatKind::nearest) {
          const long i = std::lround(q.x()), j = std::lround(q.y()), l = std::lround(q.z());
          if (i < 0 || j < 0 || l < k_begin || i >= n.x() || j >= n.y() || l >= k_end) {
            run.flush(acc, k_begin, k_end);
            continue;
          }
          if (!run.continues(int(i), int(j), int(l))) run.flush(acc, k_begin, k_end);
          run.i = int(i), run.j = int(j), run.l = int(l), ++run.pixels;
          run.add(0, FixedPointMean::kOne, grey);
          continue;
        }
        const double fx = std::floor(q.x()), fy = std::floor(q.y()), fz = std::floor(q.z());
        const int i = int(fx), j = int(fy), l = int(fz);
        if (i < 0 || j < 0 || l < 0 || i + 1 >= n.x() || j + 1 >= n.y() || l + 1 >= n.z() || l + 1 < k_begin ||
            l >= k_end) {
          run.flush(acc, k_begin, k_end);
          continue;
        }
        if (!run.continues(i, j, l)) {
          run.flush(acc, k_begin, k_end);
          prefetchCell(acc, row + du * (u + kAhead));
        }
        run.i = i, run.j = j, run.l = l, ++run.pixels;
        const float ax = float(q.x() - fx), ay = float(q.y() - fy), az = float(q.z() - fz);
        const float wx[2] = {1 - ax, ax}, wy[2] = {1 - ay, ay}, wz[2] = {1 - az, az};
        for (int c = 0; c < 8; ++c)
          run.add(c, FixedPointMean::quantisedWeight(wx[c & 1] * wy[(c >> 1) & 1] * wz[c >> 2]), grey);
      }
      run.flush(acc, k_begin, k_end);
    }
  }
}

/** Plane boundaries k_0 = 0 < k_1 < ... < k_t = n_z splitting the frames' pixels about evenly
 *  (counted on every 4th row and column), for \p threads threads. */
std::vector<int> planeSplit(const TrackedSequence& seq, const Eigen::Vector3d& lo, double s_mm, int nz, int threads) {
  std::vector<double> per_plane(std::size_t(nz), 0.0);
  double total = 0;
  for (std::size_t k = 0; k < seq.frames.size(); ++k) {
    const TrackedFrame& f = seq.frames[k];
    if (!f.valid) continue;
    for (int v = 0; v < seq.height; v += 4)
      for (int u = 0; u < seq.width; u += 4) {
        const double z = ((f.rMi * Eigen::Vector4d(u, v, 0, 1)).z() - lo.z()) / s_mm;
        per_plane[std::size_t(std::clamp(int(z), 0, nz - 1))] += 1;
        total += 1;
      }
  }
  std::vector<int> bounds{0};
  double running = 0;
  for (int l = 0; l < nz && int(bounds.size()) < threads; ++l) {
    running += per_plane[std::size_t(l)];
    if (running >= total * double(bounds.size()) / threads && l + 1 < nz && l + 1 > bounds.back())
      bounds.push_back(l + 1);
  }
  bounds.push_back(nz);
  return bounds;
}

/** \p threads slabs of about as many of the \p nz planes: their boundaries, 0 first, nz last. */
std::vector<int> evenSplit(int nz, int threads) {
  std::vector<int> bounds{0};
  for (int t = 1; t < threads; ++t)
    if (int(std::int64_t(nz) * t / threads) > bounds.back()) bounds.push_back(int(std::int64_t(nz) * t / threads));
  bounds.push_back(nz);
  return bounds;
}

/** body(k_begin, k_end) for each slab of planes between consecutive \p bounds, each on a
 *  thread of its own (the first on the caller's). */
void onSlabs(const std::vector<int>& bounds, const std::function<void(int, int)>& body) {
  std::vector<std::thread> workers;
  for (std::size_t t = 1; t + 1 < bounds.size(); ++t) workers.emplace_back(body, bounds[t], bounds[t + 1]);
  body(bounds[0], bounds[1]);
  for (std::thread& w : workers) w.join();
}

/** One pass of hole filling: every voxel of \p holes with a filled neighbour (of the 26;
 *  filled: weight > 0) takes their mean, rounded; it is then filled (weight 1) and leaves
 *  \p holes. Every voxel reads the values of the previous pass: the new values of a plane are
 *  held aside until the next plane is done (the only one after it that reads them).
 *  \return the number of voxels filled. */
std::size_t fillPass(Accumulator& acc, VoxelMask& holes) {
  const Eigen::Vector3i& n = acc.n;
  std::vector<std::uint16_t> held[2] = {std::vector<std::uint16_t>(acc.sz), std::vector<std::uint16_t>(acc.sz)};
  std::vector<std::size_t> held_at[2];
  std::size_t filled = 0;
  auto commit = [&](int plane) {
    const int b = plane & 1;
    for (const std::size_t at : held_at[b]) {
      const std::size_t q = std::size_t(plane) * acc.sz + at;
      acc.mean[q] = held[b][at];
      acc.weight[q] = 1;
      holes.clear(int(at % acc.sy), int(at / acc.sy), plane);
    }
    filled += held_at[b].size();
    held_at[b].clear();
  };
  for (int l = 0; l < n.z(); ++l) {
    const int b = l & 1;
    for (int j = 0; j < n.y(); ++j) {
      const std::uint64_t* words = holes.row(j, l);
      for (int e = 0; e < holes.rowWords(); ++e)
        for (std::uint64_t w = words[e]; w; w &= w - 1) {
          const int i = e * 64 + __builtin_ctzll(w);
          std::uint32_t total = 0, neighbours = 0;
          for (int c = std::max(0, l - 1); c <= std::min(n.z() - 1, l + 1); ++c)
            for (int bj = std::max(0, j - 1); bj <= std::min(n.y() - 1, j + 1); ++bj)
              for (int a = std::max(0, i - 1); a <= std::min(n.x() - 1, i + 1); ++a) {
                const std::size_t p = acc.index(a, bj, c);
                if (acc.weight[p]) total += acc.mean[p], ++neighbours;
              }
          if (!neighbours) continue;
          const std::size_t at = std::size_t(j) * acc.sy + std::size_t(i);
          held[b][at] = std::uint16_t((total + neighbours / 2) / neighbours);
          held_at[b].push_back(at);
        }
    }
    if (l > 0) commit(l - 1);
  }
  commit(n.z() - 1);
  return filled;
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
  checkVolumeSize(g, options.max_bytes, source, bytesPerVoxel(g.size.x()));
  ReconstructionReport r;
  for (const TrackedFrame& f : seq.frames) ++(f.valid ? r.frames_used : r.frames_skipped);
  Accumulator acc(g.size);
  const int threads = std::max(1, options.threads > 0 ? options.threads : int(std::thread::hardware_concurrency()));
  onSlabs(planeSplit(seq, lo, s_mm, g.size.z(), threads),
          [&](int k_begin, int k_end) { splatPlanes(seq, options.splat, lo, s_mm, k_begin, k_end, acc); });
  // The sweep's region: the splatted voxels closed by a cube; its holes, filled pass by pass
  // from their filled neighbours (each pass reads the previous one's values).
  const std::vector<int> even = evenSplit(g.size.z(), threads);
  {
    VoxelMask holes(g.size);
    // Whether each voxel of planes [k_begin, k_end) was splatted, into the mask (\p set) or
    // out of it (planes are whole words of the mask: threads write apart).
    auto mark = [&](bool set) {
      onSlabs(even, [&](int k_begin, int k_end) {
        for (int l = k_begin; l < k_end; ++l)
          for (int j = 0; j < g.size.y(); ++j)
            for (int i = 0; i < g.size.x(); ++i)
              if (acc.weight[acc.index(i, j, l)]) set ? holes.set(i, j, l) : holes.clear(i, j, l);
      });
    };
    mark(true);
    const std::size_t splatted = holes.count();
    holes.close(options.fill_radius);
    r.swept_voxels = holes.count();
    mark(false);
    std::size_t left = r.swept_voxels - splatted;
    r.hole_fraction_before = r.swept_voxels ? double(left) / double(r.swept_voxels) : 0.0;
    for (int pass = 0; pass <= 2 * options.fill_radius + 1 && left > 0; ++pass) {
      const std::size_t filled = fillPass(acc, holes);
      if (!filled) break;
      left -= filled;
    }
    r.hole_fraction = r.swept_voxels ? double(left) / double(r.swept_voxels) : 0.0;
  }
  // Voxels neither splatted nor filled kept mean 0, grey 0: the weights are no longer needed.
  acc.weight.reset();
  std::vector<std::uint8_t> grey(acc.count);
  onSlabs(even, [&](int k_begin, int k_end) {
    for (std::size_t q = std::size_t(k_begin) * acc.sz; q < std::size_t(k_end) * acc.sz; ++q)
      grey[q] = FixedPointMean::grey(acc.mean[q]);
  });
  if (report) *report = r;
  return Volume(g, std::move(grey));
}

}  // namespace usvs
