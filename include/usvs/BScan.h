#pragma once
/** \file BScan.h
 *  An 8-bit B-mode image together with its geometry in the probe frame. */
#include <opencv2/core.hpp>

#include "usvs/ImageGeometry.h"

namespace usvs {

/** A B-mode image: 8-bit log-compressed echo amplitude, height × width, with the
 *  geometry that maps its pixels to the probe plane, and which of its pixels are scan. */
struct BScan {
  cv::Mat1b pixels;
  ImageGeometry geometry;
  /** Empty: every pixel is scan. Else the size of pixels, 255 where the pixel is part of the scan
   *  (inside the ultrasound region and sector), 0 outside it (black surroundings, overlays, text). */
  cv::Mat1b scan;

  BScan() = default;
  explicit BScan(const ImageGeometry& g) : pixels(g.height, g.width, uchar(0)), geometry(g) {}
  BScan(cv::Mat1b p, const ImageGeometry& g) : pixels(std::move(p)), geometry(g) {}
};

/** A real-valued image on the same pixel grid (a coverage mask, a gradient map, ...). */
struct FloatImage {
  cv::Mat1f pixels;
  ImageGeometry geometry;

  FloatImage() = default;
  explicit FloatImage(const ImageGeometry& g) : pixels(g.height, g.width, 0.f), geometry(g) {}
  FloatImage(cv::Mat1f p, const ImageGeometry& g) : pixels(std::move(p)), geometry(g) {}
};

}  // namespace usvs
