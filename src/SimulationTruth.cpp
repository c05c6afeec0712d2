#include "usvs/SimulationTruth.h"

#include "usvs/OnlineNormalModel.h"

namespace usvs {

SimulationTruth::SimulationTruth(const ObjectShape& object, const ImageGeometry& image, const Controller& controller)
    : object_(object), image_(image), controller_(controller) {}

void SimulationTruth::annotate(IterationRecord& r, const ControlStep& step, const Frame& frame) {
  const bool ok = step.measured && step.measurement.ok();
  if (ok)
    r.normal_error_rad =
        meanAngleError(controller_.model(), TrueSurfaceNormals(object_), step.measurement.contour_xy, frame.wMp);
  truth_ = trueSection(object_, frame.wMp, image_);
  r.truth = &*truth_;
  if (ok) r.dice_segmented = dice(controller_.coverage(image_), truth_->coverage);
}

}  // namespace usvs
