#pragma once
/** \file SimulationTruth.h
 *  The ground truth of a simulated run, added to each iteration's record for the log: the
 *  true section at the frame's pose, the Dice of the segmented region against it, and the
 *  mean angle between the model's normals and the true surface normals. */
#include <optional>

#include "usvs/Controller.h"
#include "usvs/GroundTruth.h"
#include "usvs/ObjectShape.h"
#include "usvs/ServoSession.h"

namespace usvs {

class SimulationTruth : public RecordAnnotator {
 public:
  /** \param object the simulated object, \p controller the run's (both must outlive this) */
  SimulationTruth(const ObjectShape& object, const ImageGeometry& image, const Controller& controller);
  void annotate(IterationRecord& record, const ControlStep& step, const Frame& frame) override;

 private:
  const ObjectShape& object_;
  ImageGeometry image_;
  const Controller& controller_;
  std::optional<TrueSection> truth_;  ///< of the last record, which points to it
};

}  // namespace usvs
