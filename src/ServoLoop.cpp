#include "usvs/ServoLoop.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include <visp3/robot/vpSimulatorCamera.h>
#include <visp3/vs/vpServo.h>

#include "usvs/ElevationDither.h"
#include "usvs/Error.h"
#include "usvs/FaultInjector.h"
#include "usvs/FeatureMoments.h"
#include "usvs/ObjectShape.h"
#include "usvs/OnlineNormalModel.h"

namespace usvs {

const char* toString(RunStatus status) {
  switch (status) {
    case RunStatus::frames_dropped: return "frames_dropped";
    case RunStatus::converged: return "converged";
    case RunStatus::max_iterations: return "max_iterations";
    case RunStatus::object_lost: return "object_lost";
    case RunStatus::numerical_failure: return "numerical_failure";
  }
  return "unknown";
}

namespace {

/** The smallest distance [px] of the contour samples to the border of an image of \p g. */
double borderDistance(const std::vector<Eigen::Vector2d>& contour_px, const ImageGeometry& g) {
  double d = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : contour_px) d = std::min(d, g.borderDistance(p));
  return d;
}

}  // namespace

std::unique_ptr<SurfaceNormalModel> makeNormalModel(const ModelConfig& config, const ObjectShape* object) {
  if (config.kind == ModelKind::online) return std::make_unique<OnlineNormalModel>(config.online);
  if (config.kind == ModelKind::ground_truth) {
    if (!object)
      throw std::invalid_argument("model.kind ground_truth needs a simulated object (volume.source synthetic)");
    return std::make_unique<TrueSurfaceNormals>(*object);
  }
  return std::make_unique<EllipsoidNormalModel>(makeModelEllipsoid(config));
}

ServoLoop::ServoLoop(const Config& config, Simulator& simulator, bool record_truth)
    : config_(config),
      simulator_(simulator),
      model_(makeNormalModel(config.model, simulator.object())),
      tracker_(config.contour.inPixels(config.image.pixel_m)),
      record_truth_(record_truth) {}

Circle ServoLoop::teachCircle(const BScan& image, const std::vector<double>& seed_px) const {
  if (seed_px.size() == 3) return Circle{{seed_px[0], seed_px[1]}, seed_px[2]};
  std::string why;
  const std::optional<Circle> circle =
      seedCircle(image, config_.contour.inPixels(image.geometry.pixel_m), {seed_px[0], seed_px[1]}, &why);
  if (!circle)
    throw InputError(config_.source_file + ": contour.teach_seed_px",
                     "a point inside the object of the B-scan at probe.desired (" + why + ")");
  return *circle;
}

const Teaching& ServoLoop::teach() {
  Teaching t;
  t.pose = config_.probe.desired;
  const vpHomogeneousMatrix wMp = t.pose.matrix();
  simulator_.slicer().acquire(wMp, t.image);
  tracker_.reset();
  if (const std::vector<double>& seed = config_.contour.teach_seed_px; !seed.empty())
    tracker_.startFrom(teachCircle(t.image, seed));
  t.measurement = tracker_.measure(t.image, wMp, *model_);
  tracker_.reset();
  if (!t.measurement.ok())
    throw InputError(
        config_.source_file + (config_.contour.teach_seed_px.empty() ? ": probe.desired" : ": contour.teach_seed_px"),
        "a pose whose B-scan shows the object, to learn s* from (" +
            std::string(toString(t.measurement.report.status)) + ": " + t.measurement.report.message + ")");
  if (config_.model.kind != ModelKind::online) {  // an online estimate has seen no motion yet: known at the end
    t.cond_L = conditionNumber(t.measurement.interaction.L);
    t.near_singular = nearSingular(t.cond_L);
  }
  if (const ObjectShape* object = simulator_.object()) t.truth = trueSection(*object, wMp, config_.image);
  teaching_ = std::move(t);
  return *teaching_;
}

vpServo::vpServoIteractionMatrixType interactionType(InteractionKind kind) {
  switch (kind) {
    case InteractionKind::desired: return vpServo::DESIRED;
    case InteractionKind::mean: return vpServo::MEAN;
    case InteractionKind::current: break;
  }
  return vpServo::CURRENT;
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

bool frameDropped(const BScan& image, const BScan& previous, bool should_change) {
  const int lit = cv::countNonZero(image.pixels);
  if (lit < 0.01 * image.pixels.total()) return true;  // black: no signal
  return should_change && !previous.pixels.empty() && cv::norm(image.pixels, previous.pixels, cv::NORM_INF) == 0;
}

/** The probe of a run: a free-flying vpSimulatorCamera that executes each command
 *  latency_frames frames after it was issued, and stops at once when told to. */
class ServoLoop::Probe {
 public:
  Probe(const ServoConfig& servo, const Pose& initial) : pending_(servo.latency_frames, Screw::Zero()) {
    robot_.setSamplingTime(1.0 / servo.rate_hz);
    robot_.setMaxTranslationVelocity(servo.max_linear_speed_m_s);
    robot_.setMaxRotationVelocity(servo.max_angular_speed_rad_s);
    robot_.setPosition(initial.matrix());
  }
  vpHomogeneousMatrix wMp() { return robot_.getPosition(); }
  /** Issues \p v; moves by the command issued latency_frames ago, for one sampling period. */
  void command(const Screw& v) {
    pending_.push_back(v);
    move(pending_.front());
    pending_.pop_front();
  }
  /** Zero velocity now, and drops the commands still in flight. */
  void stop() {
    std::fill(pending_.begin(), pending_.end(), Screw::Zero());
    move(Screw::Zero());
  }

 private:
  void move(const Screw& v) {
    vpColVector screw(6);
    for (int i = 0; i < 6; ++i) screw[i] = v(i);
    robot_.setVelocity(vpRobot::CAMERA_FRAME, screw);
  }
  vpSimulatorCamera robot_;
  std::deque<Screw> pending_;
};

Screw ServoLoop::control(vpServo& task, FeatureMoments& s, const SectionMeasurement& m, IterationRecord& r,
                         RunResult& result) const {
  s.build(m.s, m.interaction.L);
  r.error = featureError(m.s, teaching_->measurement.s);
  r.cond_L = conditionNumber(m.interaction.L);
  const vpColVector v = task.computeControlLaw();
  Screw screw;
  for (int i = 0; i < 6; ++i) screw(i) = v[i];
  if (!screw.allFinite()) {
    result.status = RunStatus::numerical_failure;
    result.message = "the control law gave a non-finite velocity (cond(L) = " + std::to_string(r.cond_L) + ")";
    return Screw::Zero();
  }
  return saturate(screw, r.saturated);
}

RunResult ServoLoop::run(ServoObserver* observer) {
  if (!teaching_) teach();
  const Teaching& taught = *teaching_;
  RunResult result;
  if (taught.near_singular)
    result.warnings.push_back("cond(L) at the desired pose is " + std::to_string(taught.cond_L) +
                              ": the desired section is near-singular (a plane near a symmetry plane or parallel "
                              "to a principal plane of the model), a and l1 barely change in elevation there");

  const double dt = 1.0 / config_.servo.rate_hz;
  Probe probe(config_.servo, config_.probe.initial);
  FeatureMoments s, s_star;
  s_star.build(taught.measurement.s, taught.measurement.interaction.L);
  const RowWeights w = commensurateWeights(taught.measurement.s);  // rows in metres for vpServo's pseudo-inverse
  s.setWeights(w);
  s_star.setWeights(w);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(interactionType(config_.servo.interaction), vpServo::PSEUDO_INVERSE);
  task.setLambda(config_.servo.gain);
  task.addFeature(s, s_star);
  FaultInjector faults(config_.faults, config_.ultrasound.dynamic_range_db, config_.servo.rate_hz);

  const ObjectShape* object = record_truth_ ? simulator_.object() : nullptr;
  BScan image(config_.image), previous;
  std::optional<TrueSection> truth;
  int within = 0, dropped = 0;
  ElevationDither dither(config_.model.online, dt);  // lets the online estimate see out-of-plane motion
  const bool noisy_scanner = config_.ultrasound.frame_noise_gray > 0;
  Pose previous_pose;
  tracker_.reset();
  for (int k = 0; k < config_.servo.max_iterations && result.status == RunStatus::max_iterations; ++k) {
    const auto start = StageTimer::Clock::now();
    const vpHomogeneousMatrix wMp = probe.wMp();
    simulator_.slicer().acquire(wMp, image);
    faults.apply(k, image);
    auto t = timer_.lap(Stage::slice, start);

    IterationRecord r;
    r.iteration = k;
    r.time_s = k * dt;
    r.image = &image;
    r.pose_measured = Pose::fromMatrix(wMp);
    // A new frame must differ from the last one when the probe moved or the scanner is noisy.
    const bool should_change =
        noisy_scanner ||
        (k > 0 && (r.pose_measured.t_m != previous_pose.t_m || r.pose_measured.thetau_rad != previous_pose.thetau_rad));
    SectionMeasurement m;
    r.frame_dropped = frameDropped(image, previous, should_change);
    if (r.frame_dropped) {
      if (++dropped > config_.servo.max_held_frames) {
        result.status = RunStatus::frames_dropped;
        result.message = std::to_string(dropped) + " consecutive frames dropped (black or frozen)";
      }
    } else {
      dropped = 0;
      m = tracker_.measure(image, wMp, *model_, &timer_);
      t = StageTimer::Clock::now();
      r.measurement = &m;
      if (m.ok()) {
        r.v = control(task, s, m, r, result);
        r.fallback_points = model_->fallbackCount();
        if (r.fallback_points > 0 && config_.model.kind == ModelKind::online) {
          r.v(2) += dither.next(m.s.a, borderDistance(m.contour_px, image.geometry));
          r.v = saturate(r.v, r.saturated);
        }
        if (object) r.normal_error_rad = meanAngleError(*model_, TrueSurfaceNormals(*object), m.contour_xy, wMp);
      } else {
        result.status = RunStatus::object_lost;
        result.message = std::string("the contour failed (") + toString(m.report.status) + "): " + m.report.message;
      }
    }
    // A dropped frame is held with zero velocity; a stop is immediate, in-flight commands dropped.
    if (result.status != RunStatus::max_iterations)
      probe.stop();
    else
      probe.command(r.v);
    t = timer_.lap(Stage::control, t);
    r.pose_after = Pose::fromMatrix(probe.wMp());

    double truth_ms = 0;
    if (object) {
      truth = trueSection(*object, wMp, config_.image);
      r.truth = &*truth;
      if (m.ok()) r.dice_segmented = dice(tracker_.coverage(config_.image), truth->coverage);
      const auto now = StageTimer::Clock::now();
      truth_ms = std::chrono::duration<double, std::milli>(now - t).count();
      timer_.add(Stage::truth, truth_ms);
      t = now;
    }
    if (observer) observer->onIteration(r);
    t = timer_.lap(Stage::logging, t);
    // The loop a robot would run: the simulator's ground truth is bookkeeping, not part of it.
    timer_.add(Stage::iteration, std::chrono::duration<double, std::milli>(t - start).count() - truth_ms);

    result.iterations = k + 1;
    result.final_pose = r.pose_after;
    if (k == 0) {
      result.initial_image = BScan(image.pixels.clone(), image.geometry);
      result.initial_contour_px = m.contour_px;
    }
    if (m.ok()) {
      result.final_error = r.error;
      result.cond_L_final = r.cond_L;
      result.final_image = BScan(image.pixels.clone(), image.geometry);
      result.final_contour_px = m.contour_px;
      within = withinTolerance(r.error) ? within + 1 : 0;
      if (within >= config_.servo.convergence.hold_frames && result.status == RunStatus::max_iterations) {
        result.status = RunStatus::converged;
        result.message = "every feature error within tolerance for " + std::to_string(within) + " frames";
      }
    }
    image.pixels.copyTo(previous.pixels);
    previous_pose = r.pose_measured;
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
