#include "usvs/PlaneSearch.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <visp3/core/vpExponentialMap.h>
#include <Eigen/SVD>
#include <opencv2/imgproc.hpp>

namespace usvs {

namespace {

/** The legs of a sweep: out one way, back through the start and out the other, and once more
 *  the first way when the peak lies behind the first leg's start. */
constexpr int kMaxLegs = 3;
/** A leg also ends when it has swept this many times the range without reaching its end (σ
 *  going back and forth where the five features' law opposes the sweep). */
constexpr double kMaxLegLength = 4;
/** The second, fine pass about the first pass's peak: at a fifth of the speed (a fifth of the
 *  five features' lag behind the sweep, which a wrong L̂ makes cross the curve), over a tenth
 *  of the range (2 mm by default) each way. */
constexpr double kFineSpeed = 0.2, kFineRange = 0.1;
/** The return to the peak: σ̇ = (σ_peak − σ) / τ, capped at the pass's speed, τ = 5 periods. */
constexpr double kBackPeriods = 5;
/** The hop (S3) ends when ‖D ξ‖ is below this many tolerance_m: the five features' law takes
 *  over from there. */
constexpr double kHopTolerance = 10;
/** The retrace goes back this many of its way's frames a frame: 4 times the sweep's speed. */
constexpr std::size_t kRetraceStride = 4;

}  // namespace

const char* toString(SearchPhase phase) {
  switch (phase) {
    case SearchPhase::approach: return "approach";
    case SearchPhase::sweep: return "sweep";
    case SearchPhase::back: return "back";
    case SearchPhase::done: return "done";
    case SearchPhase::hop: return "hop";
    case SearchPhase::retrace: return "retrace";
  }
  return "unknown";
}

double speckleCorrelation(const BScan& a, const BScan& b) {
  if (a.pixels.size() != b.pixels.size()) throw std::invalid_argument("speckleCorrelation: B-scans of different sizes");
  cv::Mat1b both(a.pixels.size(), uchar(255));
  if (!a.scan.empty()) both &= a.scan;
  if (!b.scan.empty()) both &= b.scan;
  const double n = cv::countNonZero(both);
  if (n < 2) return 0;
  cv::Mat1f m;
  both.convertTo(m, CV_32F, 1.0 / 255);
  const int w = 2 * int(std::lround(0.5 * kSpeckleWindow_m / a.geometry.pixel_m)) + 1;
  cv::Mat1f m_sum;
  cv::boxFilter(m, m_sum, -1, cv::Size(w, w), cv::Point(-1, -1), false);
  cv::max(m_sum, 1.0, m_sum);
  const auto speckle = [&](const cv::Mat1b& g) {  // (g − local mean over the common scan) on it, 0 off it
    cv::Mat1f f, f_sum;
    g.convertTo(f, CV_32F);
    f = f.mul(m);
    cv::boxFilter(f, f_sum, -1, cv::Size(w, w), cv::Point(-1, -1), false);
    return cv::Mat1f((f - f_sum / m_sum).mul(m));
  };
  const cv::Mat1f sa = speckle(a.pixels), sb = speckle(b.pixels);
  const double ma = cv::sum(sa)[0] / n, mb = cv::sum(sb)[0] / n;
  const double var_a = sa.dot(sa) - n * ma * ma, var_b = sb.dot(sb) - n * mb * mb;
  if (!(var_a > 0) || !(var_b > 0)) return 0;
  return (sa.dot(sb) - n * ma * mb) / std::sqrt(var_a * var_b);
}

Screw freeMotion(const Eigen::MatrixXd& L, double ell) {
  if (L.rows() != 5 || L.cols() != 6) throw std::invalid_argument("freeMotion: L must be 5 × 6");
  // L v = (L D⁻¹)(D v): the null vector of L D⁻¹ is D n, of unit length.
  Eigen::Matrix<double, 6, 1> d_inv;
  d_inv << 1, 1, 1, 1 / ell, 1 / ell, 1 / ell;
  const Eigen::MatrixXd LDinv = L * d_inv.asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(LDinv, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 6, 1> Dn = svd.matrixV().col(5);
  return d_inv.asDiagonal() * Dn;
}

PlaneSearch::PlaneSearch(const PlaneSearchConfig& config, double ell, double rate_hz, double gain, MirrorSource mirrors)
    : config_(config), dt_(1.0 / rate_hz), gain_(gain), mirrors_(std::move(mirrors)) {
  D_ << 1, 1, 1, ell, ell, ell;
}

void PlaneSearch::start() {
  phase_ = SearchPhase::sweep;
  starting_ = true;
  found_ = false;
  sigma_ = swept_ = 0;
  fine_ = false;
  path_.clear();
  begin(config_.speed_m_s, config_.range_m);
}

void PlaneSearch::begin(double speed_m_s, double range_m) {
  speed_ = speed_m_s;
  range_ = range_m;
  origin_ = sigma_;
  direction_ = 1;
  legs_ = 1;
  leg_swept_ = 0;
  reached_ = {false, false};
  best_ = Sample();
  samples_.clear();
}

void PlaneSearch::advance(const SearchFrame& frame) {
  Screw n = frame.n;
  const Eigen::Matrix<double, 6, 1> Dn = D_.cwiseProduct(n);
  if (!starting_ && Dn.dot(D_.cwiseProduct(n_)) < 0) n = -n;  // keep the sign along the curve
  if (starting_ && !first_start_) first_start_ = frame.wMp;
  if (!starting_) {
    const vpColVector xi = vpExponentialMap::inverse(last_wMp_.inverse() * frame.wMp, 1.0);  // (S2)
    double d_sigma = 0;
    for (int i = 0; i < 6; ++i) d_sigma += D_(i) * D_(i) * n(i) * xi[i];
    sigma_ += d_sigma;
    swept_ += std::abs(d_sigma);
    leg_swept_ += std::abs(d_sigma);
  }
  n_ = n;
  last_wMp_ = frame.wMp;
  starting_ = false;
}

bool PlaneSearch::fallsOn(int side) const {
  for (const Sample& s : samples_)
    if (side * (s.sigma - best_.sigma) > 0 && s.ncc < best_.ncc - config_.ncc_drop) return true;
  return false;
}

bool& PlaneSearch::reached(int direction) { return direction > 0 ? reached_[0] : reached_[1]; }

bool PlaneSearch::reverse() {
  if (reached(-direction_) || legs_ >= kMaxLegs) return false;
  direction_ = -direction_;
  ++legs_;
  leg_swept_ = 0;
  return true;
}

double PlaneSearch::normD(const Screw& xi) const { return D_.cwiseProduct(xi).norm(); }

double PlaneSearch::distance(const vpHomogeneousMatrix& a, const vpHomogeneousMatrix& b) const {
  return normD(toScrew(vpExponentialMap::inverse(a.inverse() * b, 1.0)));
}

std::size_t PlaneSearch::nearestSwept(const vpHomogeneousMatrix& twin) const {
  std::size_t best = 0;
  double nearest = distance(path_[0], twin);
  for (std::size_t k = 1; k <= hop_start_; ++k) {
    const double d = distance(path_[k], twin);
    if (d < nearest) {
      nearest = d;
      best = k;
    }
  }
  return best;
}

Screw PlaneSearch::retrace(const SearchFrame& frame) {
  waypoint_ = std::max(waypoint_, retrace_to_ + kRetraceStride) - kRetraceStride;
  const Screw xi = toScrew(vpExponentialMap::inverse(frame.wMp.inverse() * path_[waypoint_], 1.0));
  if (waypoint_ == retrace_to_ && normD(xi) < kHopTolerance * config_.tolerance_m) {
    phase_ = SearchPhase::hop;
    return hop(frame);
  }
  return xi / (kBackPeriods * dt_);
}

Screw PlaneSearch::hop(const SearchFrame& frame) {  // (S3)
  const vpHomogeneousMatrix& twin = twins_[hops_ - 1];
  if (frame.near_border) {  // the way there would lose the section
    if (!retraced_) {       // from the sweep's pose nearest the twin, once
      retrace_to_ = nearestSwept(twin);
      if (retrace_to_ != hop_start_) {
        retraced_ = true;
        waypoint_ = path_.size() - 1;
        phase_ = SearchPhase::retrace;
        return retrace(frame);
      }
    }
    hop_cut_short_ = true;
    phase_ = SearchPhase::done;
    return Screw::Zero();
  }
  path_.push_back(frame.wMp);
  const Screw xi = toScrew(vpExponentialMap::inverse(frame.wMp.inverse() * twin, 1.0));
  if (normD(xi) < kHopTolerance * config_.tolerance_m) {
    phase_ = SearchPhase::approach;
    return Screw::Zero();
  }
  return gain_ * xi;
}

Screw PlaneSearch::step(const SearchFrame& frame) {
  if (phase_ == SearchPhase::approach || phase_ == SearchPhase::done) return Screw::Zero();
  if (phase_ == SearchPhase::retrace) return retrace(frame);
  if (phase_ == SearchPhase::hop) return hop(frame);
  advance(frame);
  path_.push_back(frame.wMp);
  if (phase_ == SearchPhase::sweep) sweep(frame);
  if (phase_ == SearchPhase::back) {
    const double e = best_.sigma - sigma_;
    if (std::abs(e) >= config_.tolerance_m) return std::clamp(e / (kBackPeriods * dt_), -speed_, speed_) * n_;
    if (fine_) {
      phase_ = SearchPhase::done;
      found_ = true;
      return Screw::Zero();
    }
    coarse_ = best_;
    coarse_legs_ = legs_;
    fine_ = true;
    phase_ = SearchPhase::sweep;
    begin(kFineSpeed * config_.speed_m_s, kFineRange * config_.range_m);
  }
  if (phase_ != SearchPhase::sweep) return Screw::Zero();
  return direction_ * speed_ * n_;
}

void PlaneSearch::sweep(const SearchFrame& frame) {
  samples_.push_back({sigma_, frame.ncc});
  if (frame.ncc > best_.ncc) best_ = samples_.back();
  if (best_.ncc >= config_.min_ncc && fallsOn(direction_)) {
    // Past a peak this way: it is the peak when ρ fell behind it too, else the rest lies behind.
    if (fallsOn(-direction_) || !reverse()) phase_ = SearchPhase::back;
  } else if (direction_ * (sigma_ - origin_) >= range_ || frame.near_border || leg_swept_ > kMaxLegLength * range_) {
    reached(direction_) = true;
    if (reverse()) return;
    if (fine_ && best_.ncc < config_.min_ncc) best_ = coarse_;  // the fine pass lost it: the first pass's peak
    if (best_.ncc >= config_.min_ncc)
      phase_ = SearchPhase::back;
    else
      endWithoutPeak();
  }
}

void PlaneSearch::endWithoutPeak() {
  if (hops_ == 0 && first_start_ && mirrors_) twins_ = mirrorTwins(*first_start_, mirrors_());
  if (hops_ < std::min(config_.mirror_hops, int(twins_.size()))) {
    ++hops_;
    hop_start_ = path_.size() - 1;
    retraced_ = false;
    phase_ = SearchPhase::hop;
  } else {
    phase_ = SearchPhase::done;
  }
}

}  // namespace usvs
