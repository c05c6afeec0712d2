#pragma once
/** \file ServoLoop.h
 *  The closed loop of the paper: teach by showing at probe.desired (s*), then servo from
 *  probe.initial with v = −λ L̂⁺ (s − s*) through vpServo, the probe a free-flying
 *  vpSimulatorCamera moved at servo.rate_hz. vpServo is given the rows of L̂ and s − s*
 *  in metres (commensurateWeights(s*), FeatureMoments.h): the same law, but its relative
 *  pseudo-inverse threshold then cuts true singularities only, not the m² of the area. */
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <visp3/vs/vpServo.h>

#include "usvs/Config.h"
#include "usvs/FeatureMoments.h"
#include "usvs/GroundTruth.h"
#include "usvs/SectionTracker.h"
#include "usvs/Simulator.h"
#include "usvs/StageTimer.h"

namespace usvs {

/** Why the loop stopped. */
enum class RunStatus {
  converged,          ///< every feature within tolerance for hold_frames frames
  max_iterations,     ///< servo.max_iterations frames without converging
  object_lost,        ///< the contour failed or the object left the image: zero velocity sent
  numerical_failure,  ///< the control law gave a non-finite velocity: zero velocity sent
  frames_dropped,     ///< more than servo.max_held_frames consecutive black or frozen frames
};
const char* toString(RunStatus status);

using Screw = Eigen::Matrix<double, 6, 1>;  ///< (vx, vy, vz, ωx, ωy, ωz) [m/s, rad/s], probe frame

/** The desired section, learned from the image at probe.desired. */
struct Teaching {
  Pose pose;  ///< probe.desired
  BScan image;
  SectionMeasurement measurement;                            ///< s* = measurement.s, with L at the desired pose
  double cond_L = std::numeric_limits<double>::quiet_NaN();  ///< cond(L*) from the model normals (NaN: online)
  bool near_singular = false;                                ///< cond_L ≥ kNearSingularCondition: warn
  std::optional<TrueSection> truth;
};

/** One control iteration: the frame acquired at pose_measured, the velocity sent, the pose
 *  reached. References are valid during the observer call only. */
struct IterationRecord {
  int iteration = 0;
  double time_s = 0;  ///< at the frame's acquisition
  const BScan* image = nullptr;
  const SectionMeasurement* measurement = nullptr;                          ///< null for a dropped frame
  Eigen::Matrix<double, 5, 1> error = Eigen::Matrix<double, 5, 1>::Zero();  ///< s − s*, α wrapped
  Screw v = Screw::Zero();                                                  ///< sent to the robot, after saturation
  Pose pose_measured;                                                       ///< where the frame was taken
  Pose pose_after;                                                          ///< after this iteration's motion
  double cond_L = 0;
  bool saturated = false;
  bool frame_dropped = false;       ///< black or frozen frame: not measured, zero velocity held
  std::size_t fallback_points = 0;  ///< contour points whose normal is the model's fallback (online)
  double normal_error_rad = std::numeric_limits<double>::quiet_NaN();  ///< mean angle, model vs true normals
  const TrueSection* truth = nullptr;                                  ///< at pose_measured (simulated volumes only)
  double dice_segmented = -1;  ///< segmented region vs true section (−1: no truth)
};

/** Receives each iteration as it happens (the CSV log, the video). */
class ServoObserver {
 public:
  virtual ~ServoObserver() = default;
  virtual void onIteration(const IterationRecord& record) = 0;
};

/** What the run ended with. */
struct RunResult {
  RunStatus status = RunStatus::max_iterations;
  std::string message;
  int iterations = 0;
  Eigen::Matrix<double, 5, 1> final_error = Eigen::Matrix<double, 5, 1>::Zero();
  Pose final_pose;
  double dice_final_vs_desired = -1;  ///< true sections at the final and desired poses (−1: no truth)
  double cond_L_final = 0;            ///< cond(L) at the last measured frame
  BScan initial_image, final_image;   ///< the first and the last segmented frames
  std::vector<Eigen::Vector2d> initial_contour_px, final_contour_px;
  std::vector<std::string> warnings;
};

/** The visual servoing loop on the simulator. */
class ServoLoop {
 public:
  /** \param simulator the volume and virtual probe (must outlive the loop)
   *  \param record_truth compute the true section of every frame for the records (the
   *  simulator's bookkeeping, not part of the loop a robot would run: bench turns it off) */
  ServoLoop(const Config& config, Simulator& simulator, bool record_truth = true);

  /** Learns s* at probe.desired: the contour starts from contour.teach_seed_px when given
   *  (the user's click), else from the automatic initial circle; the servo's first frame
   *  starts from the automatic circle in both cases.
   *  \throws InputError naming probe.desired when the section cannot be segmented there, or
   *  contour.teach_seed_px when no circle can be grown from that seed. */
  const Teaching& teach();
  /** Servos from probe.initial until a stop condition; teach() first. */
  RunResult run(ServoObserver* observer);
  const StageTimer& timer() const { return timer_; }

 private:
  class Probe;
  /** The initial circle of the seed [u, v, r] as given, or of [u, v] with its radius
   *  estimated in \p image (seedCircle()). */
  Circle teachCircle(const BScan& image, const std::vector<double>& seed_px) const;
  bool withinTolerance(const Eigen::Matrix<double, 5, 1>& e) const;
  /** v = −λ L⁺ (s − s*) through vpServo (rows weighted to metres), saturated; zero (and result's status set) when
   *  not finite. Fills r.error, r.cond_L, r.saturated. */
  Screw control(vpServo& task, FeatureMoments& s, const SectionMeasurement& m, IterationRecord& r,
                RunResult& result) const;
  /** Scales the screw down (direction kept) to the linear and angular speed limits. */
  Screw saturate(const Screw& v, bool& saturated) const;

  Config config_;
  Simulator& simulator_;
  std::unique_ptr<SurfaceNormalModel> model_;
  SectionTracker tracker_;
  StageTimer timer_;
  std::optional<Teaching> teaching_;
  bool record_truth_;
};

/** Whether a frame carries no image: black (under 1 % of its pixels lit), or frozen (equal
 *  to the previous frame although it \p should_change: the probe moved, or the scanner's
 *  acquisition noise makes every real frame new). */
bool frameDropped(const BScan& image, const BScan& previous, bool should_change);

/** vpServo's interaction-matrix type for servo.interaction: current → CURRENT (L̂ = L(s),
 *  the paper), desired → DESIRED (L* from the teaching, constant), mean → MEAN ((L + L*)/2). */
vpServo::vpServoIteractionMatrixType interactionType(InteractionKind servo_interaction);

/** The normal model that config.model describes; \p object is the simulated object, for
 *  model.kind ground_truth (Simulator::object(), null without one).
 *  \throws std::invalid_argument for ground_truth without an object (the config loader refuses
 *  that combination first). */
std::unique_ptr<SurfaceNormalModel> makeNormalModel(const ModelConfig& config, const ObjectShape* object);

}  // namespace usvs
