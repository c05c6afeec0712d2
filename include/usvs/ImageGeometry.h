#pragma once
/** \file ImageGeometry.h
 *  Pixel ↔ probe-plane geometry of a B-scan (../shared/method.md, "Frames and units"). */
#include <algorithm>

#include <Eigen/Core>

namespace usvs {

/** Geometry of a B-scan in the probe frame.
 *  Pixel (u, v) (column, row) maps to the image plane z = 0 of the probe frame as
 *  x = (u − u0)·s, y = v·s with u0 = (width − 1)/2 and s = pixel_m (metres).
 *  x is lateral, y axial (depth, into the tissue); the transducer face is y = 0. */
struct ImageGeometry {
  int width = 256;          ///< columns [px]
  int height = 256;         ///< rows [px]
  double pixel_m = 0.2e-3;  ///< square pixel size [m]

  double u0() const { return 0.5 * (width - 1); }
  /** Lateral coordinate x [m] of column u [px]. */
  double x(double u) const { return (u - u0()) * pixel_m; }
  /** Axial coordinate y [m] of row v [px]. */
  double y(double v) const { return v * pixel_m; }
  /** Column u [px] of lateral coordinate x [m]. */
  double u(double x) const { return x / pixel_m + u0(); }
  /** Row v [px] of axial coordinate y [m]. */
  double v(double y) const { return y / pixel_m; }
  /** Probe-plane point (x, y) [m] of pixel (u, v). */
  Eigen::Vector2d toProbe(const Eigen::Vector2d& uv) const { return {x(uv.x()), y(uv.y())}; }
  /** Pixel (u, v) of probe-plane point (x, y) [m]. */
  Eigen::Vector2d toPixel(const Eigen::Vector2d& xy) const { return {u(xy.x()), v(xy.y())}; }
  /** Distance [px] of pixel position (u, v) to the nearest image border (pixel centres 0 and
   *  width − 1, 0 and height − 1); negative outside. */
  double borderDistance(const Eigen::Vector2d& uv) const {
    return std::min(std::min(uv.x(), width - 1.0 - uv.x()), std::min(uv.y(), height - 1.0 - uv.y()));
  }
  bool operator==(const ImageGeometry& o) const {
    return width == o.width && height == o.height && pixel_m == o.pixel_m;
  }
};

}  // namespace usvs
