#pragma once
/** \file ServoSession.h
 *  One servo run of a taught Controller between its drivers: frames from an ImageSource,
 *  commands to a ProbeHolder, each iteration to the observers (the log, the video), until the
 *  controller stops. What the run ended with is gathered here, not in the controller. */
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "usvs/Controller.h"
#include "usvs/EllipsoidFit.h"
#include "usvs/GroundTruth.h"
#include "usvs/ImageSource.h"
#include "usvs/ProbeHolder.h"
#include "usvs/StageTimer.h"

namespace usvs {

/** One control iteration: the frame acquired at pose_measured, the velocity sent, the pose
 *  reached. References are valid during the observer call only. */
struct IterationRecord {
  int iteration = 0;
  double time_s = 0;  ///< at the frame's acquisition
  const BScan* image = nullptr;
  const SectionMeasurement* measurement = nullptr;                ///< null for a dropped frame
  Eigen::VectorXd error = Eigen::VectorXd::Zero(Features::size);  ///< s − s*, α wrapped (5 or 6 features)
  Screw v = Screw::Zero();                                        ///< sent to the robot, after saturation
  Pose pose_measured;                                             ///< where the frame was taken
  Pose pose_after;  ///< after this iteration's motion, as far as the probe holder knows it
  double cond_L = 0;
  bool saturated = false;
  bool frame_dropped = false;       ///< black, frozen or out of order: not measured, zero velocity held
  std::size_t fallback_points = 0;  ///< contour points whose normal is the model's fallback (online)
  double normal_error_rad = std::numeric_limits<double>::quiet_NaN();  ///< mean angle, model vs true normals
  const TrueSection* truth = nullptr;                                  ///< at pose_measured (simulated volumes only)
  double dice_segmented = -1;                             ///< segmented region vs true section (−1: no truth)
  double ncc = std::numeric_limits<double>::quiet_NaN();  ///< servo.plane_search: ρ (ControlStep)
  SearchPhase search_phase = SearchPhase::approach;
  double search_sigma = std::numeric_limits<double>::quiet_NaN();  ///< [m]
};

/** Receives each iteration as it happens (the CSV log, the video). */
class ServoObserver {
 public:
  virtual ~ServoObserver() = default;
  virtual void onIteration(const IterationRecord& record) = 0;
};

/** Adds what only a simulation knows to each record (its ground truth) before the observers
 *  see it; its time is the truth stage, left out of the iteration's. */
class RecordAnnotator {
 public:
  virtual ~RecordAnnotator() = default;
  /** \p frame: the frame of \p record, \p step what the controller made of it. */
  virtual void annotate(IterationRecord& record, const ControlStep& step, const Frame& frame) = 0;
};

/** What the run ended with. */
struct RunResult {
  RunStatus status = RunStatus::running;
  std::string message;
  int iterations = 0;
  int out_of_order_frames = 0;   ///< frames dropped because older than the last one
  std::vector<double> reply_ms;  ///< per frame: from the frame in hand to its command issued (the latency) [ms]
  Eigen::VectorXd final_error = Eigen::VectorXd::Zero(Features::size);  ///< 5 or 6 features
  Pose final_pose;
  double dice_final_vs_desired = -1;  ///< true sections at the final and desired poses (−1: no truth)
  double cond_L_final = 0;            ///< cond(L) at the last measured frame
  BScan initial_image, final_image;   ///< the first and the last segmented frames
  std::vector<Eigen::Vector2d> initial_contour_px, final_contour_px;
  std::vector<std::string> warnings;
  /** servo.plane_search's outcome (method not none): whether the peak was found, its ρ, the
   *  length swept ∫|σ̇| dt [m] and the legs of the sweep, the mirror twins gone to. */
  struct PlaneSearchOutcome {
    SearchPhase phase = SearchPhase::approach;
    bool found = false;
    double best_ncc = -1, swept_m = 0;
    int legs = 0, hops = 0;
  };
  std::optional<PlaneSearchOutcome> plane_search;
  /** model.kind refined: the ellipsoid's last estimate and the contour points it was fitted to. */
  struct RefinedModelOutcome {
    EllipsoidParameters estimate;
    std::size_t points = 0;
  };
  std::optional<RefinedModelOutcome> refined_model;
};

/** servo.desired_image, the saved desired B-scan that teaching by showing can learn s* from
 *  instead of a frame (`usvs run --igtl`, `usvs replay`), on the image section \p image;
 *  empty when the key is empty. \p frames names the frames it must match in the message.
 *  \throws InputError naming the key when it is not a readable 8-bit image of that size */
BScan readDesiredImage(const Config& config, const ImageGeometry& image, const std::string& frames);

/** The warning of a near-singular desired section, when \p teaching is one. */
std::vector<std::string> teachingWarnings(const Teaching& teaching);

/** Servos with \p controller (taught) from the frames of \p source, commands to \p holder, until
 *  the controller stops or the source ends (with the source's endStatus()); the holder's stop()
 *  is called last, once. Stage durations: slice (waiting for and receiving the frame), control,
 *  truth (the annotator), logging (the observer), iteration (the whole, less truth); and per
 *  frame, RunResult::reply_ms (measurement and control: the frame in hand to its command issued).
 *  \param annotator the simulation's ground truth, or null */
RunResult servo(Controller& controller, ImageSource& source, ProbeHolder& holder, ServoObserver* observer,
                RecordAnnotator* annotator, StageTimer& timer);

}  // namespace usvs
