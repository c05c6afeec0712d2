#include "usvs/ServoSession.h"

#include <chrono>

#include "usvs/Error.h"
#include "usvs/PngFile.h"
#include "usvs/RefinedEllipsoidModel.h"

namespace usvs {

BScan readDesiredImage(const Config& config, const ImageGeometry& image, const std::string& frames) {
  if (config.servo.desired_image.empty()) return {};
  const std::string& path = config.servo.desired_image;
  const std::string expected = "an 8-bit PNG of " + std::to_string(image.width) + "×" + std::to_string(image.height) +
                               " pixels (" + frames + ")";
  cv::Mat1b grey;
  try {
    grey = readGreyPng(path);
  } catch (const InputError& e) {
    throw InputError(config.source_file + ": servo.desired_image", expected, e.what());
  }
  if (grey.rows != image.height || grey.cols != image.width)
    throw InputError(config.source_file + ": servo.desired_image", expected, path);
  return BScan(grey, image);
}

std::vector<std::string> teachingWarnings(const Teaching& teaching) {
  if (!teaching.near_singular) return {};
  return {"cond(L) at the desired pose is " + std::to_string(teaching.cond_L) +
          ": the desired section is near-singular (a plane near a symmetry plane or parallel "
          "to a principal plane of the model), a and l1 barely change in elevation there"};
}

RunResult servo(Controller& controller, ImageSource& source, ProbeHolder& holder, ServoObserver* observer,
                RecordAnnotator* annotator, StageTimer& timer) {
  RunResult result;
  result.warnings = teachingWarnings(controller.teaching());
  Frame frame;
  bool stopped = false;
  for (int k = 0; result.status == RunStatus::running; ++k) {
    const auto start = StageTimer::Clock::now();
    if (!source.next(frame)) {
      result.status = source.endStatus();
      result.message = source.endMessage();
      break;
    }
    auto t = timer.lap(Stage::slice, start);
    const ControlStep c = controller.step(frame, source.now_s());
    if (stopsAtOnce(c.status)) {
      holder.stop(c.iteration, c.status, c.message);
      stopped = true;
    } else {
      holder.command(c.iteration, c.v, frame.wMp);
    }
    // The control stage: the step and the command, without the measurement's own stages.
    const auto commanded = StageTimer::Clock::now();
    const double reply_ms = std::chrono::duration<double, std::milli>(commanded - t).count();
    timer.add(Stage::control, reply_ms - c.measure_ms);
    result.reply_ms.push_back(reply_ms);
    t = commanded;

    IterationRecord r;
    r.iteration = c.iteration;
    r.time_s = frame.time_s;
    r.image = &frame.image;
    r.measurement = c.measured ? &c.measurement : nullptr;
    r.error = c.error;
    r.v = c.v;
    r.pose_measured = Pose::fromMatrix(frame.wMp);
    r.pose_after = Pose::fromMatrix(holder.wMp());
    r.cond_L = c.cond_L;
    r.saturated = c.saturated;
    r.frame_dropped = c.frame_dropped;
    r.fallback_points = c.fallback_points;
    r.ncc = c.ncc;
    r.search_phase = c.search_phase;
    r.search_sigma = c.search_sigma;
    double truth_ms = 0;
    if (annotator) {
      annotator->annotate(r, c, frame);
      const auto now = StageTimer::Clock::now();
      truth_ms = std::chrono::duration<double, std::milli>(now - t).count();
      timer.add(Stage::truth, truth_ms);
      t = now;
    }
    if (observer) observer->onIteration(r);
    t = timer.lap(Stage::logging, t);
    // The loop a robot would run: a simulation's ground truth is bookkeeping, not part of it.
    timer.add(Stage::iteration, std::chrono::duration<double, std::milli>(t - start).count() - truth_ms);

    result.iterations = k + 1;
    result.final_pose = r.pose_after;
    const bool ok = c.measured && c.measurement.ok();
    if (k == 0) {
      result.initial_image = BScan(frame.image.pixels.clone(), frame.image.geometry);
      if (ok) result.initial_contour_px = c.measurement.contour_px;
    }
    if (ok) {
      result.final_error = c.error;
      result.cond_L_final = c.cond_L;
      result.final_image = BScan(frame.image.pixels.clone(), frame.image.geometry);
      result.final_contour_px = c.measurement.contour_px;
    }
    result.status = c.status;
    result.message = c.message;
  }
  result.out_of_order_frames = controller.outOfOrderFrames();
  if (const PlaneSearch* search = controller.planeSearch())
    result.plane_search = RunResult::PlaneSearchOutcome{search->phase(),       search->found(), search->bestNcc(),
                                                        search->sweptLength(), search->legs(),  search->hops()};
  if (const auto* refined = dynamic_cast<const RefinedEllipsoidModel*>(&controller.model()))
    result.refined_model = RunResult::RefinedModelOutcome{refined->estimate(), refined->pointCount()};
  if (!stopped) holder.stop(result.iterations, result.status, result.message);
  return result;
}

}  // namespace usvs
