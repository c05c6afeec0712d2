#pragma once
/** \file GroundTruth.h
 *  The true cross-section of the simulated object at a probe pose, for tests, logs and
 *  figures (the controller's s and s* always come from the image); and the object's true
 *  surface normals, which stand behind L when model.kind is ground_truth. */
#include <optional>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "usvs/BScan.h"
#include "usvs/Moments.h"
#include "usvs/ObjectShape.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {

/** The true section S of the object by the image plane. */
struct TrueSection {
  FloatImage coverage;  ///< fraction of each pixel inside S, in [0, 1]
  Moments moments;      ///< exact for an ellipsoid (closed form), else from dense sampling
  Features features;
  bool cuts = false;  ///< whether the plane cuts the object inside the image at all
};

/** The true section at probe pose wMp on the image grid. An ellipsoid uses its closed
 *  form for the moments; other shapes sample the implicit surface on a
 *  supersample × supersample grid per pixel. */
TrueSection trueSection(const ObjectShape& object, const vpHomogeneousMatrix& wMp, const ImageGeometry& image,
                        int supersample = 4);

/** The true object's surface normals, as a normal model: behind L with model.kind
 *  ground_truth (the exact model, a reference), and what the logged normal_error measures
 *  every model's normals against. */
class TrueSurfaceNormals : public SurfaceNormalModel {
 public:
  explicit TrueSurfaceNormals(const ObjectShape& object) : object_(object) {}
  Eigen::Vector3d normal(const Eigen::Vector3d& wP, std::size_t) const override { return object_.normal(wP); }
  std::vector<MirrorPlane> mirrorPlanes() const override { return object_.mirrorPlanes(); }

 private:
  const ObjectShape& object_;
};

/** Dice overlap 2|A∩B| / (|A| + |B|) of two coverage images of equal geometry. */
double dice(const FloatImage& a, const FloatImage& b);

}  // namespace usvs
