#pragma once
/** \file FixedPointMean.h
 *  A voxel's weighted mean grey in 4 bytes while a sweep is splatted, in the spirit of PLUS's
 *  vtkPasteSliceIntoVolume (which keeps the running mean in the output voxel and the weight in
 *  an unsigned short, 256 to a pixel): the running mean m and the accumulated weight a, both
 *  16-bit fixed point with 8 fractional bits (mean in 1/256 grey, weight in 1/256 pixel).
 *
 *  Adding grey g [0, 255] with weight r [1/256 pixel]: m ← round((a·m + r·256·g) / (a + r)),
 *  a ← a + r, in exact 32-bit integer arithmetic (a·m + r·256·g < 2³² since a + r ≤ 65535 and
 *  m ≤ 65280); several greys may be added at once, with one rounding. Rounding error: after N
 *  additions without saturation, m/256 differs from the
 *  exact mean of the added greys under the quantised weights, Σr·g / Σr, by at most N/512 grey
 *  (each rounding adds ≤ 1/512 grey, weighted by A_k/A_N ≤ 1 where A_k is the weight after
 *  addition k). Quantising a weight w ∈ [0, 1] to r = round(256·w) moves the mean from
 *  Σw·g / Σw by at most N·max|g − mean| / (2·Σr) grey. Saturation: once a + r would exceed
 *  65535 (≈ 256 pixels' weight), a is taken as 65535 − r, so that the mean stays a convex
 *  combination of the added greys: it becomes a running average over the last ≈ 256 pixels,
 *  its rounding error then within 65535/(512·r) grey for additions of weight r. */
#include <cstdint>

namespace usvs {

struct FixedPointMean {
  static constexpr std::uint32_t kOne = 256;          ///< a whole pixel's weight, one grey level
  static constexpr std::uint32_t kMaxWeight = 65535;  ///< the largest accumulated weight

  /** r = round(256·w) for a weight w ∈ [0, 1]. */
  static std::uint32_t quantisedWeight(float w) { return std::uint32_t(w * float(kOne) + 0.5f); }

  /** Adds \p grey with weight \p r (1 ≤ r ≤ kOne) to the mean \p m and weight \p a. */
  static void add(std::uint16_t& m, std::uint16_t& a, std::uint32_t r, std::uint32_t grey) {
    addSum(m, a, r, r * kOne * grey);
  }

  /** Adds greys g_k with weights r_k at once: \p r = Σ r_k (≤ 65280), \p s = Σ r_k·256·g_k
   *  (one rounding for them all). */
  static void addSum(std::uint16_t& m, std::uint16_t& a, std::uint32_t r, std::uint32_t s) {
    const std::uint32_t before = a + r > kMaxWeight ? kMaxWeight - r : a;
    const std::uint32_t after = before + r;
    m = std::uint16_t((before * m + s + after / 2) / after);
    a = std::uint16_t(after);
  }

  /** The grey of a mean: m/256 rounded to the nearest level (m ≤ 65280 gives ≤ 255). */
  static std::uint8_t grey(std::uint16_t m) { return std::uint8_t((m + kOne / 2) / kOne); }
};

}  // namespace usvs
