#pragma once
/** \file Controller.h
 *  The visual servoing controller of the paper, apart from any simulator or robot: it learns
 *  s* from one B-scan (teach by showing), then takes one frame at a time (a B-scan with the
 *  probe pose it was taken at and its time stamps) and returns the velocity screw to send with
 *  the state of the run. It owns everything the control needs: the section tracker, vpServo
 *  with v = −λ L̂⁺ (s − s*) (rows in metres, commensurateWeights(s*), FeatureMoments.h), the
 *  speed saturation, the convergence counter, the elevation dither of the online model, the
 *  hold of dropped frames, the frame-age watchdog and the stop on loss. Where frames come from
 *  and where commands go is the drivers' business (ImageSource.h, ProbeHolder.h). */
#include <limits>
#include <optional>
#include <string>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/vs/vpServo.h>
#include <Eigen/Core>

#include "usvs/BScan.h"
#include "usvs/Config.h"
#include "usvs/ElevationDither.h"
#include "usvs/FeatureMoments.h"
#include "usvs/ImageSource.h"
#include "usvs/PlaneSearch.h"
#include "usvs/RunStatus.h"
#include "usvs/SecantUpdate.h"
#include "usvs/SectionTracker.h"
#include "usvs/StageTimer.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {

/** The desired section, learned from one B-scan. */
struct Teaching {
  Pose pose;  ///< where the B-scan was taken
  BScan image;
  SectionMeasurement measurement;                            ///< s* = measurement.s, with L at the desired pose
  double cond_L = std::numeric_limits<double>::quiet_NaN();  ///< cond(L*) from the model normals (NaN: online)
  bool near_singular = false;                                ///< cond_L ≥ kNearSingularCondition: warn
};

/** What the controller made of one frame. */
struct ControlStep {
  int iteration = 0;  ///< the frame's index since the teaching, from 0
  RunStatus status = RunStatus::running;
  std::string message;             ///< why the run stopped (empty while running)
  Screw v = Screw::Zero();         ///< to send, after saturation; zero when the frame is held or the run stops at once
  SectionMeasurement measurement;  ///< of this frame; not measured (report not ok) when dropped
  bool measured = false;           ///< the frame was segmented (not dropped, not stale, not out of order)
  Eigen::VectorXd error = Eigen::VectorXd::Zero(Features::size);  ///< s − s*, α wrapped (5 or 6 features)
  double cond_L = 0;
  bool saturated = false;
  bool frame_dropped = false;       ///< black, frozen or out of order: not measured, zero velocity held
  bool out_of_order = false;        ///< older (source time stamp) than the last frame: dropped, counted
  std::size_t fallback_points = 0;  ///< contour points whose normal is the model's fallback (online)
  double measure_ms = 0;            ///< the measurement's share of the step (preprocess to interaction) [ms]
  /** servo.plane_search: ρ with the taught B-scan (NaN without the search or not measured), the phase and σ [m]. */
  double ncc = std::numeric_limits<double>::quiet_NaN();
  SearchPhase search_phase = SearchPhase::approach;
  double search_sigma = std::numeric_limits<double>::quiet_NaN();
};

/** The law v = −λ L̂⁺ (s − s*): its L̂, on the first \p rows features of s. */
struct Law {
  InteractionKind interaction = InteractionKind::current;
  int rows = Features::size;
  bool operator==(const Law& o) const { return interaction == o.interaction && rows == o.rows; }
  bool operator!=(const Law& o) const { return !(*this == o); }
};

/** The controller. Not copyable: vpServo keeps pointers to its features. */
class Controller {
 public:
  /** \param model the normals behind L (must outlive the controller)
   *  \param timer where the stage durations go (preprocess, contour, moments, interaction), or null */
  Controller(const Config& config, SurfaceNormalModel& model, StageTimer* timer = nullptr);
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;
  ~Controller();

  /** Learns s* from \p image taken at \p wMp: the contour starts from contour.teach_seed_px when
   *  given (the user's click), else from the automatic initial circle; the servo's first frame
   *  then starts from the automatic circle. Restarts the run (iteration 0, running).
   *  \returns false, with the contour's outcome in \p why, when the section cannot be segmented
   *  \throws InputError naming contour.teach_seed_px when no circle can be grown from that seed */
  bool teach(const BScan& image, const vpHomogeneousMatrix& wMp, std::string* why);
  bool taught() const { return taught_; }
  const Teaching& teaching() const { return teaching_; }

  /** One frame of the servo, received at local time \p frame.received_s, processed at local time
   *  \p now_s [s]. A frame older than igtl.max_frame_age_ms (now − received) stops the run
   *  stale_frame; one whose time stamp is not after the last one is dropped and counted; black or
   *  frozen frames are held with zero velocity up to servo.max_held_frames; a failed contour
   *  stops the run object_lost. Once stopped, every further step returns the stop, zero velocity.
   *  Requires teach(). */
  ControlStep step(const Frame& frame, double now_s);

  RunStatus status() const { return status_; }
  /** Frames dropped because they were older than the last one. */
  int outOfOrderFrames() const { return out_of_order_; }
  /** Fraction of each pixel inside the last contour (for overlaps with a ground truth). */
  FloatImage coverage(const ImageGeometry& geometry) const { return tracker_.coverage(geometry); }
  const SurfaceNormalModel& model() const { return model_; }
  /** The search for the plane (servo.plane_search.method not none, after teach()), else null. */
  const PlaneSearch* planeSearch() const { return search_ ? &*search_ : nullptr; }
  /** The law now: servo.interaction on servo.features's count after teach(); the current L on the
   *  five from the plane search's sweep on, for (S1) needs L̂ n = 0 (PlaneSearch.h). */
  const Law& law() const { return law_; }

 private:
  bool withinTolerance(const Eigen::VectorXd& e) const;
  /** v = −λ L⁺ (s − s*) through vpServo (rows weighted to metres), saturated; zero (and the run
   *  stopped numerical_failure) when not finite. Fills c.error, c.cond_L, c.saturated, and L_hat_. */
  Screw control(ControlStep& c, const vpHomogeneousMatrix& wMp);
  /** The search's secant correction (SecantUpdate.h) of the five rows of \p L at \p wMp: observed
   *  in the sweep and the return to its peak, kept through a hop, reset in an approach. */
  void correct(const ControlStep& c, const vpHomogeneousMatrix& wMp, Eigen::MatrixXd& L);
  /** Scales the screw down (direction kept) to the linear and angular speed limits. */
  Screw saturate(const Screw& v, bool& saturated) const;
  void stop(RunStatus status, std::string message, ControlStep& c);
  /** Adds the search's σ̇ n (PlaneSearch.h, S1) to c.v, or during a hop puts its (S3) in place of c.v,
   *  saturated again; fills c.ncc and the phase. n is that of the five rows of L_hat_: called after
   *  control() in the same frame. */
  void search(const BScan& image, const vpHomogeneousMatrix& wMp, ControlStep& c);
  /** Sets the law to \p law, a new vpServo task. */
  void setLaw(const Law& law);
  /** Stops converged when the five features held their tolerance, and the search (if any) is done. */
  void checkConvergence(ControlStep& c);

  Config config_;
  SurfaceNormalModel& model_;
  StageTimer* timer_;
  SectionTracker tracker_;
  int count_;  ///< features measured and logged: 5 or 6 (servo.features)
  Law law_;    ///< servo.interaction on count_ features, then the plane search's (current L, five)
  Teaching teaching_;
  bool taught_ = false;
  FeatureMoments s_, s_star_;
  std::optional<vpServo> task_;  ///< the law; set up anew by setLaw()
  ElevationDither dither_;
  std::optional<PlaneSearch> search_;
  std::optional<SecantUpdate> secant_;  ///< with the search and servo.plane_search.secant_gain > 0
  Eigen::MatrixXd L_hat_;               ///< this frame's L̂ of the law (count_ × 6, correct()ed): search()'s n
  RunStatus status_ = RunStatus::running;
  std::string message_;
  int iteration_ = 0, within_ = 0, dropped_ = 0, out_of_order_ = 0;
  bool has_last_ = false;
  double last_time_s_ = 0;
  BScan previous_;
  Pose previous_pose_;
};

/** Whether \p a and \p b have the same size and grey levels. */
bool samePixels(const cv::Mat1b& a, const cv::Mat1b& b);

/** Whether a frame carries no image: black (under 1 % of its pixels lit), or frozen (equal
 *  to the previous frame although it \p should_change: the probe moved, or the scanner's
 *  acquisition noise makes every real frame new). */
bool frameDropped(const BScan& image, const BScan& previous, bool should_change);

/** vpServo's interaction-matrix type for servo.interaction: current → CURRENT (L̂ = L(s),
 *  the paper), desired → DESIRED (L* from the teaching, constant), mean → MEAN ((L + L*)/2). */
vpServo::vpServoIteractionMatrixType interactionType(InteractionKind servo_interaction);

}  // namespace usvs
