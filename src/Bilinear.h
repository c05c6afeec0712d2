#pragma once
/** \file Bilinear.h
 *  Bilinear interpolation of a float image at continuous pixel coordinates (u, v) [px], pixel
 *  centres at integers (private to src/: the contour and the edge fit). */
#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

namespace usvs {

/** J at (u0 + a, v0 + b) by bilinear interpolation of its 2 × 2 pixels from (u0, v0). */
inline double bilinear(const cv::Mat1f& J, int u0, int v0, double a, double b) {
  const float* r0 = J.ptr<float>(v0);
  const float* r1 = J.ptr<float>(v0 + 1);
  return (1 - b) * ((1 - a) * r0[u0] + a * r0[u0 + 1]) + b * ((1 - a) * r1[u0] + a * r1[u0 + 1]);
}

/** J at (u, v), coordinates clamped to the image (≥ 2 × 2). */
inline double sampleBilinear(const cv::Mat1f& J, double u, double v) {
  u = std::clamp(u, 0.0, double(J.cols - 1));
  v = std::clamp(v, 0.0, double(J.rows - 1));
  const int u0 = std::min(int(u), J.cols - 2), v0 = std::min(int(v), J.rows - 2);
  return bilinear(J, u0, v0, u - u0, v - v0);
}

/** J at (u, v), for 0 ≤ u < cols − 1 and 0 ≤ v < rows − 1 (no clamp). */
inline double interiorBilinear(const cv::Mat1f& J, double u, double v) {
  const int u0 = int(u), v0 = int(v);
  return bilinear(J, u0, v0, u - u0, v - v0);
}

/** Whether (u, v) lies in the scan region \p scan (BScan::scan: empty means every pixel; else
 *  the pixel nearest to (u, v), clamped to the image, is non-zero). */
inline bool inScan(const cv::Mat1b& scan, double u, double v) {
  if (scan.empty()) return true;
  const int iu = std::clamp(int(std::lround(u)), 0, scan.cols - 1),
            iv = std::clamp(int(std::lround(v)), 0, scan.rows - 1);
  return scan(iv, iu) != 0;
}

}  // namespace usvs
