#pragma once
/** \file SectionTracker.h
 *  The visual measurement of each frame: the cross-section segmented by the polar
 *  contour (a cold start on the first frame, tracking afterwards), its moments, the
 *  features s and their interaction matrix L from the normal model. */
#include <optional>
#include <string>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "usvs/BScan.h"
#include "usvs/Config.h"
#include "usvs/ContourInitialisation.h"
#include "usvs/InteractionMatrix.h"
#include "usvs/Moments.h"
#include "usvs/PolarContour.h"
#include "usvs/Preprocessing.h"
#include "usvs/StageTimer.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {

/** What one frame gave. */
struct SectionMeasurement {
  ContourReport report;                     ///< the contour's outcome; nothing below is valid unless ok()
  std::vector<Eigen::Vector2d> contour_px;  ///< N samples (u, v) [px]
  std::vector<Eigen::Vector2d> contour_xy;  ///< the same in the probe plane [m]
  Moments moments;                          ///< of the region the contour encloses (exact), probe plane [SI]
  Features s;                               ///< (xg, yg, α, a, l1) [SI]
  Interaction interaction;                  ///< L (5×6) at this frame's pose, model normals
  bool ok() const { return report.ok(); }
};

/** Segments the object's section frame after frame and measures s and L. */
class SectionTracker {
 public:
  /** \param features 5, or 6 for the skew invariant's row too (servo.features) */
  explicit SectionTracker(const ContourParameters& config, int features = Features::size);

  /** Measures the section in \p image taken at probe pose \p wMp. The first call (and the
   *  first after reset()) starts cold from the automatic initial circle (or the circle of
   *  startFrom()), and resets the
   *  model; later calls track from the previous contour. The model is updated with each
   *  contour before L is computed from it. Stage durations go to \p timer when given
   *  (preprocess, contour, moments, interaction). */
  SectionMeasurement measure(const BScan& image, const vpHomogeneousMatrix& wMp, SurfaceNormalModel& model,
                             StageTimer* timer = nullptr);
  /** Fraction of each pixel inside the last contour (for overlaps with the truth). */
  FloatImage coverage(const ImageGeometry& geometry) const { return contour_.coverage(geometry); }
  /** Forgets the previous contour: the next frame starts cold. */
  void reset() {
    tracking_ = false;
    start_.reset();
  }
  /** The next cold start begins from \p circle instead of the automatic initial circle
   *  (a user's seed); once only. */
  void startFrom(const Circle& circle) {
    tracking_ = false;
    start_ = circle;
  }

 private:
  ContourParameters config_;
  Preprocessor preprocessor_;
  PolarContour contour_;
  int features_;  ///< 5 or 6 (servo.features): whether L_skew is computed
  bool tracking_ = false;
  std::optional<Circle> start_;  ///< the seed of the next cold start, when given
};

}  // namespace usvs
