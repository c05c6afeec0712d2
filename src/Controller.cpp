#include "usvs/Controller.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "usvs/Error.h"
#include "usvs/Moments.h"

namespace usvs {

namespace {

/** The smallest distance [px] of the contour samples to the border of an image of \p g. */
double borderDistance(const std::vector<Eigen::Vector2d>& contour_px, const ImageGeometry& g) {
  double d = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : contour_px) d = std::min(d, g.borderDistance(p));
  return d;
}

/** Why the search ended without the taught plane: its best ρ, and its hops to mirror twins. */
std::string planeNotFound(const PlaneSearch& search, const PlaneSearchConfig& config) {
  std::string why = "no B-scan along the five features' free motion correlates with the taught one (best NCC " +
                    std::to_string(search.bestNcc()) +
                    " < servo.plane_search.min_ncc = " + std::to_string(config.min_ncc) + ")";
  if (search.hops() == 0) return why;
  why += ", nor after " + std::to_string(search.hops()) + " hop(s) to mirror twins";
  if (search.hopCutShort()) why += " (the last one stopped where the section neared the image's border)";
  return why;
}

}  // namespace

vpServo::vpServoIteractionMatrixType interactionType(InteractionKind kind) {
  switch (kind) {
    case InteractionKind::desired: return vpServo::DESIRED;
    case InteractionKind::mean: return vpServo::MEAN;
    case InteractionKind::current: break;
  }
  return vpServo::CURRENT;
}

bool samePixels(const cv::Mat1b& a, const cv::Mat1b& b) {
  if (a.size() != b.size()) return false;
  // Row by row, to the first that differs: a new frame differs in its first row already.
  for (int v = 0; v < a.rows; ++v)
    if (std::memcmp(a.ptr<uchar>(v), b.ptr<uchar>(v), a.cols) != 0) return false;
  return true;
}

bool frameDropped(const BScan& image, const BScan& previous, bool should_change) {
  const int lit = cv::countNonZero(image.pixels);
  if (lit < 0.01 * image.pixels.total()) return true;  // black: no signal
  return should_change && !previous.pixels.empty() && samePixels(image.pixels, previous.pixels);
}

Controller::Controller(const Config& config, SurfaceNormalModel& model, StageTimer* timer)
    : config_(config),
      model_(model),
      timer_(timer),
      tracker_(config.contour.inPixels(config.image.pixel_m), featureCount(config.servo.features)),
      count_(featureCount(config.servo.features)),
      s_(count_),
      s_star_(count_),
      dither_(config.model.online, 1.0 / config.servo.rate_hz) {}

Controller::~Controller() {
  if (task_) task_->kill();
}

bool Controller::teach(const BScan& image, const vpHomogeneousMatrix& wMp, std::string* why) {
  Teaching t;
  t.pose = Pose::fromMatrix(wMp);
  t.image = BScan(image.pixels.clone(), image.geometry);
  t.image.scan = image.scan;
  tracker_.reset();
  std::optional<Circle> seed_circle;
  if (const std::vector<double>& seed = config_.contour.teach_seed_px; !seed.empty()) {
    seed_circle = teachSeedCircle(t.image, config_.contour.inPixels(image.geometry.pixel_m), seed, config_.source_file);
    tracker_.startFrom(*seed_circle);
  }
  t.measurement = tracker_.measure(t.image, wMp, model_);
  tracker_.reset();
  if (config_.contour.start == ContourStart::seed && seed_circle) tracker_.startFrom(*seed_circle);
  taught_ = t.measurement.ok();
  if (!taught_) {
    if (why) *why = std::string(toString(t.measurement.report.status)) + ": " + t.measurement.report.message;
    return false;
  }
  if (config_.model.kind != ModelKind::online) {  // an online estimate has seen no motion yet: known at the end
    t.cond_L = conditionNumber(featureRows(t.measurement.interaction, count_));
    t.near_singular = nearSingular(t.cond_L);
  }
  teaching_ = std::move(t);

  s_star_.build(teaching_.measurement.s, featureRows(teaching_.measurement.interaction, count_));
  const RowWeights w =
      commensurateWeights(teaching_.measurement.s, count_);  // rows in metres for vpServo's pseudo-inverse
  s_.setWeights(w);
  s_star_.setWeights(w);
  setLaw({config_.servo.interaction, count_});
  dither_ = ElevationDither(config_.model.online, 1.0 / config_.servo.rate_hz);
  search_.reset();
  secant_.reset();
  const PlaneSearchConfig& search = config_.servo.plane_search;
  const double ell = std::sqrt(teaching_.measurement.s.a / M_PI);
  if (search.method != PlaneSearchKind::none) {
    search_.emplace(search, ell, config_.servo.rate_hz, config_.servo.gain,
                    [&model = model_] { return model.mirrorPlanes(); });
    if (search.secant_gain > 0) secant_.emplace(search.secant_gain, search.secant_frames, ell);
  }
  status_ = RunStatus::running;
  message_.clear();
  iteration_ = within_ = dropped_ = out_of_order_ = 0;
  has_last_ = false;
  previous_ = BScan();
  return true;
}

void Controller::setLaw(const Law& law) {
  unsigned int select = 0;
  for (int i = 0; i < law.rows; ++i) select |= vpBasicFeature::FEATURE_LINE[i];
  // A new task: vpServo::kill() empties the feature lists only once, and never the selections.
  if (task_) task_->kill();
  task_.emplace();
  task_->setServo(vpServo::EYEINHAND_CAMERA);
  task_->setInteractionMatrixType(interactionType(law.interaction), vpServo::PSEUDO_INVERSE);
  task_->setLambda(config_.servo.gain);
  task_->addFeature(s_, s_star_, select);
  law_ = law;
}

bool Controller::withinTolerance(const Eigen::VectorXd& e) const {
  const ConvergenceConfig& c = config_.servo.convergence;
  const double a_star = teaching_.measurement.s.a;
  return std::abs(e(0)) < c.xg_m && std::abs(e(1)) < c.yg_m && std::abs(e(2)) < c.alpha_rad &&
         std::abs(e(3)) < c.area_fraction * a_star && std::abs(e(4)) < c.l1_m &&
         (e.size() <= Features::size || std::abs(e(5)) < c.skew);
}

Screw Controller::saturate(const Screw& v, bool& saturated) const {
  const double linear = v.head<3>().norm() / config_.servo.max_linear_speed_m_s;
  const double angular = v.tail<3>().norm() / config_.servo.max_angular_speed_rad_s;
  const double excess = std::max({1.0, linear, angular});
  saturated = excess > 1.0;
  return v / excess;
}

void Controller::stop(RunStatus status, std::string message, ControlStep& c) {
  status_ = status;
  message_ = std::move(message);
  c.status = status_;
  c.message = message_;
  if (stopsAtOnce(status)) c.v = Screw::Zero();
}

void Controller::correct(const ControlStep& c, const vpHomogeneousMatrix& wMp, Eigen::MatrixXd& L) {
  if (!secant_) return;
  const SearchPhase phase = search_->phase();
  if (phase == SearchPhase::approach)
    secant_->reset();
  else if (phase == SearchPhase::sweep || phase == SearchPhase::back)
    secant_->observe(wMp, c.error, L);
  else
    secant_->pause();
  L.topRows(Features::size) += secant_->correction();
}

Screw Controller::control(ControlStep& c, const vpHomogeneousMatrix& wMp) {
  const SectionMeasurement& m = c.measurement;
  c.error = featureError(m.s, teaching_.measurement.s, count_);
  L_hat_ = featureRows(m.interaction, count_);
  correct(c, wMp, L_hat_);
  s_.build(m.s, L_hat_);
  c.cond_L = conditionNumber(L_hat_);
  const Screw screw = toScrew(task_->computeControlLaw());
  if (!screw.allFinite()) {
    stop(RunStatus::numerical_failure,
         "the control law gave a non-finite velocity (cond(L) = " + std::to_string(c.cond_L) + ")", c);
    return Screw::Zero();
  }
  return saturate(screw, c.saturated);
}

void Controller::search(const BScan& image, const vpHomogeneousMatrix& wMp, ControlStep& c) {
  SearchFrame f;
  f.ncc = c.ncc = speckleCorrelation(image, teaching_.image);
  f.wMp = wMp;
  if (search_->phase() == SearchPhase::sweep || search_->phase() == SearchPhase::back)  // else step() ignores n
    f.n = freeMotion(L_hat_.topRows(Features::size), search_->ell());
  // Two bands from the border: the contour's band would leave the image next.
  f.near_border =
      borderDistance(c.measurement.contour_px, image.geometry) < 2 * config_.contour.band_m / image.geometry.pixel_m;
  const Screw w = search_->step(f);
  c.v = search_->drives() ? w : Screw(c.v + w);
  if (!c.v.allFinite()) {
    stop(RunStatus::numerical_failure,
         "the plane search gave a non-finite velocity (cond(L) = " + std::to_string(c.cond_L) + ")", c);
    return;
  }
  c.v = saturate(c.v, c.saturated);
  c.search_phase = search_->phase();
  c.search_sigma = search_->sigma();
}

void Controller::checkConvergence(ControlStep& c) {
  within_ = withinTolerance(c.error.head(law_.rows)) ? within_ + 1 : 0;
  if (within_ < config_.servo.convergence.hold_frames) return;
  const std::string held = "every feature error within tolerance for " + std::to_string(within_) + " frames";
  if (!search_) return stop(RunStatus::converged, held, c);
  if (search_->phase() == SearchPhase::approach) {
    // (S1) needs L̂ n = 0 for the n of the current five-feature L: from the sweep on, the law is
    // on the five features and L̂ = L, whatever servo.features and servo.interaction.
    const Law sweep{InteractionKind::current, Features::size};
    if (law_ != sweep) setLaw(sweep);
    search_->start();
  }
  if (search_->phase() == SearchPhase::done && search_->found())
    stop(RunStatus::converged,
         held + ", at the peak of the B-scan's correlation with the taught one along the free motion (NCC " +
             std::to_string(search_->bestNcc()) + ")",
         c);
}

ControlStep Controller::step(const Frame& frame, double now_s) {
  ControlStep c;
  c.iteration = iteration_;
  if (status_ != RunStatus::running) {
    c.status = status_;
    c.message = message_;
    return c;
  }
  ++iteration_;
  const BScan& image = frame.image;
  const double age_s = now_s - frame.received_s;
  if (age_s > config_.igtl.max_frame_age_s) {
    stop(RunStatus::stale_frame,
         "a frame " + std::to_string(1e3 * age_s) +
             " ms old (igtl.max_frame_age_ms = " + std::to_string(1e3 * config_.igtl.max_frame_age_s) + ")",
         c);
    return c;
  }
  if (has_last_ && !(frame.time_s > last_time_s_)) {  // out of order: dropped and counted, never a stop
    c.out_of_order = c.frame_dropped = true;
    ++out_of_order_;
    return c;
  }
  // A new frame must differ from the last one when the probe moved or the scanner is noisy.
  const Pose pose = Pose::fromMatrix(frame.wMp);
  const bool should_change =
      frame.always_new ||
      (has_last_ && (pose.t_m != previous_pose_.t_m || pose.thetau_rad != previous_pose_.thetau_rad));
  c.frame_dropped = frameDropped(image, previous_, should_change);
  if (c.frame_dropped) {
    if (++dropped_ > config_.servo.max_held_frames)
      stop(RunStatus::frames_dropped, std::to_string(dropped_) + " consecutive frames dropped (black or frozen)", c);
  } else {
    dropped_ = 0;
    const auto measure_start = StageTimer::Clock::now();
    c.measurement = tracker_.measure(image, frame.wMp, model_, timer_);
    c.measure_ms = std::chrono::duration<double, std::milli>(StageTimer::Clock::now() - measure_start).count();
    c.measured = true;
    if (c.measurement.ok()) {
      c.v = control(c, frame.wMp);
      c.fallback_points = model_.fallbackCount();
      if (c.fallback_points > 0 && config_.model.kind == ModelKind::online && status_ == RunStatus::running) {
        c.v(2) += dither_.next(c.measurement.s.a, borderDistance(c.measurement.contour_px, image.geometry));
        c.v = saturate(c.v, c.saturated);
      }
      if (search_ && status_ == RunStatus::running) search(image, frame.wMp, c);
    } else {
      stop(RunStatus::object_lost,
           std::string("the contour failed (") + toString(c.measurement.report.status) +
               "): " + c.measurement.report.message,
           c);
    }
  }
  if (c.measurement.ok() && status_ == RunStatus::running) checkConvergence(c);
  if (search_ && status_ == RunStatus::running && search_->phase() == SearchPhase::done && !search_->found())
    stop(RunStatus::plane_not_found,
         planeNotFound(*search_, config_.servo.plane_search) + "; cond(L) = " + std::to_string(c.cond_L) +
             " where it ended",
         c);
  if (status_ == RunStatus::running && iteration_ >= config_.servo.max_iterations)
    stop(RunStatus::max_iterations,
         "servo.max_iterations = " + std::to_string(config_.servo.max_iterations) + " reached", c);
  image.pixels.copyTo(previous_.pixels);
  previous_pose_ = pose;
  last_time_s_ = frame.time_s;
  has_last_ = true;
  return c;
}

}  // namespace usvs
