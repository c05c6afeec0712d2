#pragma once
/** \file IgtlImage.h
 *  The geometry of an OpenIGTLink IMAGE message against the probe frame of
 *  ../shared/method.md (docs/igtl.md draws it).
 *
 *  An IMAGE carries a matrix whose columns are the directions of the pixel axes i (columns),
 *  j (rows) and k, scaled by the spacing, and whose translation is the position of the image's
 *  *centre*, the pixel position ((W − 1)/2, (H − 1)/2) between the first and last pixel
 *  centres, in the reference frame (mm; LPS, which usvs reads as its world frame, only in
 *  metres). Call that the image-centre frame c: origin at the centre, x along i, y along j,
 *  z = x × y. The probe frame's origin is the top centre of the image instead (method.md:
 *  pixel (u, v) at x = (u − u0)·s, y = v·s, u0 = (W − 1)/2), so that
 *
 *      pMc = translation (0, (H − 1)/2 · s, 0)       [m; H rows of s metres]
 *
 *  with equal axes. A probe that is not the image's own frame adds the calibration
 *  igtl.image_to_probe, the probe frame's pose in that top-centre frame t (tMp, identity by
 *  default):
 *
 *      wMp = wMc · cMt · tMp,  cMt = pMc⁻¹ (the top-centre frame t is p when tMp = I). */
#include <visp3/core/vpHomogeneousMatrix.h>

#include "usvs/ImageGeometry.h"

namespace usvs {

/** tMc: the image-centre frame c in the top-centre frame t, (0, (H − 1)/2 · s, 0) [m]. */
vpHomogeneousMatrix topCentreMimageCentre(const ImageGeometry& g);

/** wMp = wMc · tMc⁻¹ · tMp, the probe pose of an IMAGE whose matrix (unit axes, centre in m) is
 *  \p wMc, for the calibration \p tMp. */
vpHomogeneousMatrix probePoseOfImage(const vpHomogeneousMatrix& wMc, const ImageGeometry& g,
                                     const vpHomogeneousMatrix& tMp);

/** wMc = wMp · tMp⁻¹ · tMc, the IMAGE matrix (unit axes, centre in m) of a B-scan taken at
 *  probe pose \p wMp: the inverse of probePoseOfImage(). */
vpHomogeneousMatrix imageMatrixOfProbe(const vpHomogeneousMatrix& wMp, const ImageGeometry& g,
                                       const vpHomogeneousMatrix& tMp);

}  // namespace usvs
