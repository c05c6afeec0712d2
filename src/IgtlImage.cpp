#include "usvs/IgtlImage.h"

namespace usvs {

vpHomogeneousMatrix topCentreMimageCentre(const ImageGeometry& g) {
  return vpHomogeneousMatrix(0.0, 0.5 * (g.height - 1) * g.pixel_m, 0.0, 0.0, 0.0, 0.0);
}

vpHomogeneousMatrix probePoseOfImage(const vpHomogeneousMatrix& wMc, const ImageGeometry& g,
                                     const vpHomogeneousMatrix& tMp) {
  return wMc * topCentreMimageCentre(g).inverse() * tMp;
}

vpHomogeneousMatrix imageMatrixOfProbe(const vpHomogeneousMatrix& wMp, const ImageGeometry& g,
                                       const vpHomogeneousMatrix& tMp) {
  return wMp * tMp.inverse() * topCentreMimageCentre(g);
}

}  // namespace usvs
