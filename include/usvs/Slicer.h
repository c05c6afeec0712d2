#pragma once
/** \file Slicer.h
 *  The virtual probe: the B-scan of a volume at any 6-DOF probe pose, by trilinear
 *  resampling, with per-frame acquisition noise as on a real scanner. */
#include <cstdint>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "usvs/BScan.h"
#include "usvs/Volume.h"

namespace usvs {

/** Cuts B-scans out of a volume. Pixel (u, v) is the probe-plane point
 *  (x, y, 0) = ((u − u0)·s, v·s, 0), in the world at wMp·(x, y, 0); outside the volume
 *  the image is black. */
class Slicer {
 public:
  /** \param volume the B-mode volume (must outlive the slicer)
   *  \param image the B-scan geometry
   *  \param frame_noise_gray std of the per-frame acquisition noise [grey levels], 0: none
   *  \param seed seeds the noise sequence */
  Slicer(const Volume& volume, const ImageGeometry& image, double frame_noise_gray, std::uint64_t seed);

  /** The noise-free B-scan at probe pose wMp, written into \p out (resized if needed). */
  void slice(const vpHomogeneousMatrix& wMp, BScan& out) const;
  /** One acquisition: the B-scan at wMp plus this frame's noise; consecutive frames of a
   *  still probe differ. */
  void acquire(const vpHomogeneousMatrix& wMp, BScan& out);
  BScan acquire(const vpHomogeneousMatrix& wMp);
  const ImageGeometry& geometry() const { return image_; }

 private:
  const Volume& volume_;
  ImageGeometry image_;
  std::vector<std::int8_t> noise_;  ///< a long table of rounded Gaussian noise, read from a random offset
  std::uint64_t state_;
};

}  // namespace usvs
