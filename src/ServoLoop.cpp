#include "usvs/ServoLoop.h"

#include <chrono>
#include <cmath>

#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/vs/vpServo.h>

#include "usvs/Error.h"
#include "usvs/FeatureMoments.h"
#include "usvs/ObjectShape.h"

namespace usvs {

const char* toString(RunStatus status) {
  switch (status) {
    case RunStatus::converged: return "converged";
    case RunStatus::max_iterations: return "max_iterations";
    case RunStatus::object_lost: return "object_lost";
    case RunStatus::numerical_failure: return "numerical_failure";
  }
  return "unknown";
}

std::unique_ptr<SurfaceNormalModel> makeNormalModel(const ModelConfig& config) {
  return std::make_unique<EllipsoidNormalModel>(makeModelEllipsoid(config));
}

ServoLoop::ServoLoop(const Config& config, Simulator& simulator, bool record_truth)
    : config_(config),
      simulator_(simulator),
      model_(makeNormalModel(config.model)),
      tracker_(config.contour),
      record_truth_(record_truth) {}

const Teaching& ServoLoop::teach() {
  Teaching t;
  t.pose = config_.probe.desired;
  const vpHomogeneousMatrix wMp = t.pose.matrix();
  simulator_.slicer().acquire(wMp, t.image);
  tracker_.reset();
  t.measurement = tracker_.measure(t.image, wMp, *model_);
  tracker_.reset();
  if (!t.measurement.ok())
    throw InputError(config_.source_file + ": probe.desired",
                     "a pose whose B-scan shows the object, to learn s* from (" +
                         std::string(toString(t.measurement.report.status)) + ": " + t.measurement.report.message + ")");
  t.cond_L = conditionNumber(t.measurement.interaction.L);
  t.near_singular = nearSingular(t.cond_L);
  if (const ObjectShape* object = simulator_.object()) t.truth = trueSection(*object, wMp, config_.image);
  teaching_ = std::move(t);
  return *teaching_;
}

bool ServoLoop::withinTolerance(const Eigen::Matrix<double, 5, 1>& e) const {
  const ConvergenceConfig& c = config_.servo.convergence;
  const double a_star = teaching_->measurement.s.a;
  return std::abs(e(0)) < c.xg_m && std::abs(e(1)) < c.yg_m && std::abs(e(2)) < c.alpha_rad &&
         std::abs(e(3)) < c.area_fraction * a_star && std::abs(e(4)) < c.l1_m;
}

Screw ServoLoop::saturate(const Screw& v, bool& saturated) const {
  const double linear = v.head<3>().norm() / config_.servo.max_linear_speed_m_s;
  const double angular = v.tail<3>().norm() / config_.servo.max_angular_speed_rad_s;
  const double excess = std::max({1.0, linear, angular});
  saturated = excess > 1.0;
  return v / excess;
}

RunResult ServoLoop::run(ServoObserver* observer) {
  if (!teaching_) teach();
  const Teaching& taught = *teaching_;
  RunResult result;
  if (taught.near_singular)
    result.warnings.push_back("cond(L) at the desired pose is " + std::to_string(taught.cond_L) +
                              ": the desired section is near-singular (e.g. a symmetry plane), a and l1 barely "
                              "change in elevation there");

  const double dt = 1.0 / config_.servo.rate_hz;
  vpSimulatorCamera robot;
  robot.setSamplingTime(dt);
  robot.setMaxTranslationVelocity(config_.servo.max_linear_speed_m_s);
  robot.setMaxRotationVelocity(config_.servo.max_angular_speed_rad_s);
  robot.setPosition(config_.probe.initial.matrix());

  FeatureMoments s, s_star;
  s_star.build(taught.measurement.s, taught.measurement.interaction.L);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
  task.setLambda(config_.servo.gain);
  task.addFeature(s, s_star);

  const ObjectShape* object = record_truth_ ? simulator_.object() : nullptr;
  BScan image(config_.image);
  std::optional<TrueSection> truth;
  int held = 0;
  tracker_.reset();
  for (int k = 0; k < config_.servo.max_iterations; ++k) {
    const auto start = StageTimer::Clock::now();
    const vpHomogeneousMatrix wMp = robot.getPosition();
    simulator_.slicer().acquire(wMp, image);
    auto t = timer_.lap("slice", start);
    const SectionMeasurement m = tracker_.measure(image, wMp, *model_, &timer_);
    t = StageTimer::Clock::now();

    IterationRecord r;
    r.iteration = k;
    r.time_s = k * dt;
    r.image = &image;
    r.measurement = &m;
    r.pose_measured = Pose::fromMatrix(wMp);
    bool stop = false;
    if (!m.ok()) {
      result.status = RunStatus::object_lost;
      result.message = std::string("the contour failed (") + toString(m.report.status) + "): " + m.report.message;
      stop = true;
    } else {
      s.build(m.s, m.interaction.L);
      r.error = featureError(m.s, taught.measurement.s);
      const vpColVector v = task.computeControlLaw();
      for (int i = 0; i < 6; ++i) r.v(i) = v[i];
      r.cond_L = conditionNumber(m.interaction.L);
      if (!r.v.allFinite()) {
        r.v.setZero();
        result.status = RunStatus::numerical_failure;
        result.message = "the control law gave a non-finite velocity (cond(L) = " + std::to_string(r.cond_L) + ")";
        stop = true;
      } else {
        r.v = saturate(r.v, r.saturated);
      }
    }
    vpColVector v(6);
    for (int i = 0; i < 6; ++i) v[i] = r.v(i);
    robot.setVelocity(vpRobot::CAMERA_FRAME, v);
    t = timer_.lap("control", t);
    r.pose_after = Pose::fromMatrix(robot.getPosition());
    double truth_ms = 0;
    if (object) {
      truth = trueSection(*object, wMp, config_.image);
      r.truth = &*truth;
      if (m.ok()) r.dice_segmented = dice(tracker_.coverage(config_.image), truth->coverage);
      const auto now = StageTimer::Clock::now();
      truth_ms = std::chrono::duration<double, std::milli>(now - t).count();
      timer_.add("truth", truth_ms);
      t = now;
    }
    if (observer) observer->onIteration(r);
    t = timer_.lap("logging", t);
    // The loop a robot would run: the simulator's ground truth is bookkeeping, not part of it.
    timer_.add("iteration", std::chrono::duration<double, std::milli>(t - start).count() - truth_ms);

    result.iterations = k + 1;
    result.final_pose = r.pose_after;
    if (m.ok()) result.final_error = r.error;
    if (k == 0) {
      result.initial_image = BScan(image.pixels.clone(), image.geometry);
      result.initial_contour_px = m.contour_px;
    }
    if (m.ok()) {
      result.final_image = BScan(image.pixels.clone(), image.geometry);
      result.final_contour_px = m.contour_px;
    }
    if (stop) break;
    held = withinTolerance(r.error) ? held + 1 : 0;
    if (held >= config_.servo.convergence.hold_frames) {
      result.status = RunStatus::converged;
      result.message = "every feature error within tolerance for " + std::to_string(held) + " frames";
      break;
    }
  }
  if (result.status == RunStatus::max_iterations)
    result.message = "servo.max_iterations = " + std::to_string(config_.servo.max_iterations) + " reached";
  if (object && taught.truth) {
    const TrueSection final_truth = trueSection(*object, result.final_pose.matrix(), config_.image);
    result.dice_final_vs_desired = dice(final_truth.coverage, taught.truth->coverage);
  }
  return result;
}

}  // namespace usvs
