#include "usvs/ServoLoop.h"

#include <stdexcept>

#include "usvs/Error.h"
#include "usvs/ObjectShape.h"
#include "usvs/OnlineNormalModel.h"
#include "usvs/RefinedEllipsoidModel.h"
#include "usvs/SimulatedProbe.h"
#include "usvs/SimulatedScanner.h"
#include "usvs/SimulationTruth.h"

namespace usvs {

std::unique_ptr<SurfaceNormalModel> makeNormalModel(const ModelConfig& config, const ObjectShape* object) {
  if (config.kind == ModelKind::online) return std::make_unique<OnlineNormalModel>(config.online);
  if (config.kind == ModelKind::ground_truth) {
    if (!object)
      throw std::invalid_argument("model.kind ground_truth needs a simulated object (volume.source synthetic)");
    return std::make_unique<TrueSurfaceNormals>(*object);
  }
  if (config.kind == ModelKind::refined)
    return std::make_unique<RefinedEllipsoidModel>(EllipsoidParameters::of(config), config.refined);
  return std::make_unique<EllipsoidNormalModel>(makeModelEllipsoid(config));
}

ServoLoop::ServoLoop(const Config& config, Simulator& simulator, bool record_truth)
    : config_(config),
      simulator_(simulator),
      model_(makeNormalModel(config.model, simulator.object())),
      controller_(config, *model_, &timer_),
      record_truth_(record_truth) {}

const Teaching& ServoLoop::teach() {
  const vpHomogeneousMatrix wMp = config_.probe.desired.matrix();
  BScan image(config_.image);
  simulator_.slicer().acquire(wMp, image);
  std::string why;
  if (!controller_.teach(image, wMp, &why))
    throw InputError(
        config_.source_file + (config_.contour.teach_seed_px.empty() ? ": probe.desired" : ": contour.teach_seed_px"),
        "a pose whose B-scan shows the object, to learn s* from (" + why + ")");
  if (const ObjectShape* object = simulator_.object()) desired_truth_ = trueSection(*object, wMp, config_.image);
  return controller_.teaching();
}

RunResult ServoLoop::run(ServoObserver* observer) {
  if (!controller_.taught()) teach();
  SimulatedProbe probe(config_.servo, config_.probe.initial);
  SimulatedScanner scanner(config_, simulator_.slicer(), probe);
  const ObjectShape* object = record_truth_ ? simulator_.object() : nullptr;
  std::optional<SimulationTruth> truth;
  if (object) truth.emplace(*object, config_.image, controller_);
  RunResult result = servo(controller_, scanner, probe, observer, truth ? &*truth : nullptr, timer_);
  if (object && desired_truth_) {
    const TrueSection final_truth = trueSection(*object, result.final_pose.matrix(), config_.image);
    result.dice_final_vs_desired = dice(final_truth.coverage, desired_truth_->coverage);
  }
  return result;
}

}  // namespace usvs
