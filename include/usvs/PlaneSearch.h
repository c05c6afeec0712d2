#pragma once
/** \file PlaneSearch.h
 *  The search for the learned plane along the motion that the five features leave free
 *  (servo.plane_search, docs/plane_search.md).
 *
 *  Five features fix five of the probe's six degrees of freedom: the poses whose section has the
 *  learned s* form a curve through probe.desired, tangent to n, the null space of the 5 × 6 L.
 *  Along that curve the section keeps its five features, but the B-scan does not: the tissue's
 *  speckle is the taught one only in the taught plane. Once the features (five, or six with the
 *  skew, which tells apart curves of equal five: docs/sixth_feature.md) are within tolerance, the
 *  probe sweeps the curve,
 *
 *      v = −λ L̂⁺ (s − s*) + σ̇ n,      L̂ n = 0,                                          (S1)
 *
 *  the redundancy formalism of vpServo::secondaryTask with P = I − L̂⁺L̂ (P n = n, so the
 *  sweep does not disturb the five; hence the law from the sweep on is on the five features and
 *  L̂ = L, whatever servo.features and servo.interaction gave the approach: Controller::law(); L + ΔL
 *  with servo.plane_search.secant_gain, SecantUpdate.h),
 *  records ρ, the normalised cross-correlation of each B-scan
 *  with the taught one, and goes back to where ρ peaked.
 *
 *  Units: D = diag(1, 1, 1, ℓ, ℓ, ℓ) with ℓ = √(a* / π) [m], the equivalent radius of the desired
 *  section, so that ‖D v‖ [m/s] is the speed of a point of the section at that radius; n is a
 *  unit vector of that norm, σ [m] the coordinate along the curve:
 *
 *      σ_k = σ_(k−1) + (D n)ᵀ D ξ_k,   ξ_k = log(p_(k−1)M p_k) (vpExponentialMap, dt = 1)     (S2)
 *
 *  The curve through where the five converged may not pass through the taught plane: its mirror
 *  image in a plane of symmetry of the object has the same five features (MirrorTwins.h). When a
 *  sweep finds no peak, the probe goes from where the sweep ended to the next mirror twin of where
 *  the five first converged,
 *
 *      v = λ ξ,   ξ = log(pM_twin) (vpExponentialMap, dt = 1), the five features' law off,       (S3)
 *
 *  and the search begins again from there: approach, sweep. A hop whose way brings the section
 *  near the image's border is tried once more from another start: the probe goes back the way it
 *  came, through the poses p_k of the hop and of the sweep in reverse (retrace), to the pose of
 *  the sweep nearest the twin, k* = argmin_k ‖D log(p_kM_twin)‖, and hops from there. The retrace
 *  follows p_k, k falling by kRetraceStride a frame, with v = ξ_k / τ, ξ_k = log(pM_(p_k)), τ = 5
 *  frame periods. The sweep's σ is no coordinate to go back by: off the taught plane cond(L)
 *  reaches 10⁴, n turns from frame to frame, and the same σ is not the same pose on the way out and
 *  back.
 */
#include <array>
#include <functional>
#include <optional>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

#include "usvs/BScan.h"
#include "usvs/Config.h"
#include "usvs/MirrorTwins.h"
#include "usvs/Pose.h"

namespace usvs {

/** Where the search is. */
enum class SearchPhase {
  approach,  ///< the five features have not converged yet: no secondary motion
  sweep,     ///< along ±n, recording ρ
  back,      ///< to the σ where ρ peaked
  done,      ///< at the peak (found()), or swept out without a peak of min_ncc and without a twin left, or a
             ///< hop cut short twice where the section neared the image's border
  hop,       ///< to a mirror twin of where the five first converged (S3), then approach again
  retrace,   ///< after a hop cut short, back through its poses and the sweep's to the sweep's nearest the twin
};
const char* toString(SearchPhase phase);

/** The side of the square window of the speckle's local mean: 1 mm [m]. */
constexpr double kSpeckleWindow_m = 1e-3;

/** ρ(a, b): the normalised cross-correlation Σ (a' − ā')(b' − b̄') / √(Σ (a' − ā')² Σ (b' − b̄')²)
 *  of the two B-scans' speckle, g' = g − ⟨g⟩, the grey levels less their mean over a window of
 *  kSpeckleWindow_m, both over the pixels that are scan in both (BScan::scan; every pixel when
 *  empty) [1, in −1..1]; 0 when either is uniform there. Without its local mean, the section and
 *  the depth profile that every pose of the free motion shares do not count: ρ is the speckle's,
 *  the same only in the same plane. The two must have the same size. */
double speckleCorrelation(const BScan& a, const BScan& b);

/** The unit null vector n of the 5 × 6 \p L (rows xg, yg, α, a, l1, SI) in the norm ‖D n‖ = 1
 *  of \p ell [m] (above): the motion that changes none of the five features to first order. */
Screw freeMotion(const Eigen::MatrixXd& L, double ell);

/** What the search sees of one frame. */
struct SearchFrame {
  double ncc = 0;            ///< ρ of the frame with the taught B-scan
  vpHomogeneousMatrix wMp;   ///< where the frame was taken
  Screw n = Screw::Zero();   ///< freeMotion() of the frame's L̂ at ell(), either sign
  bool near_border = false;  ///< the section is near the image's border: no sweeping on that way
};

/** The sweep and return of (S1): one frame at a time, the secondary velocity σ̇ n to add to the
 *  five-feature law. Starts in approach; start() begins the sweep where the five converged: at
 *  speed_mm_s along ±n, range_mm each way, to a peak of ρ (≥ min_ncc, ncc_drop lower on both
 *  sides), back to it, then a second pass about it at a fifth of the speed over a tenth of the
 *  range, and back to that pass's peak. */
class PlaneSearch {
 public:
  /** The planes of symmetry of the normals' model (SurfaceNormalModel::mirrorPlanes), asked for at
   *  the first hop: a model refined online knows more of the object by then. */
  using MirrorSource = std::function<std::vector<MirrorPlane>()>;

  /** \param ell ℓ [m] \param rate_hz the frames' rate (servo.rate_hz) \param gain λ of (S3) [1/s]
   *  \param mirrors the model's planes of symmetry; none when empty */
  PlaneSearch(const PlaneSearchConfig& config, double ell, double rate_hz, double gain, MirrorSource mirrors = {});

  /** Begins the sweep at the next frame (σ = 0 there), first along +n. */
  void start();
  /** The secondary velocity for \p frame [m/s, rad/s], probe frame; zero in approach and done;
   *  in retrace and hop (drives()), the whole velocity, in place of the five features' law. */
  Screw step(const SearchFrame& frame);
  /** Whether step() gives the whole velocity, the five features' law off (retrace, hop). */
  bool drives() const { return phase_ == SearchPhase::retrace || phase_ == SearchPhase::hop; }

  SearchPhase phase() const { return phase_; }
  double ell() const { return D_(3); }  ///< ℓ [m]
  /** Done at a peak of ρ ≥ min_ncc with ρ lower by ncc_drop on both of its sides. */
  bool found() const { return found_; }
  double sigma() const { return sigma_; }                    ///< (S2) [m]
  double bestNcc() const { return best_.ncc; }               ///< the peak's ρ so far (−1 before the sweep)
  double sweptLength() const { return swept_; }              ///< ∫|σ̇| dt so far [m]
  int legs() const { return fine_ ? coarse_legs_ : legs_; }  ///< sweeps along one way of the first pass
  int hops() const { return hops_; }                         ///< mirror twins gone to so far
  /** Whether the last hop ended where the section neared the image's border, after its retry from
   *  the nearest swept pose if there was another (then done, not found). */
  bool hopCutShort() const { return hop_cut_short_; }

 private:
  struct Sample {
    double sigma = 0, ncc = -1;
  };
  /** σ advanced by (S2) to \p wMp, with n's sign kept from the last frame. */
  void advance(const SearchFrame& frame);
  /** Whether some sample on side \p side (±1) of the peak lies ncc_drop below it. */
  bool fallsOn(int side) const;
  bool& reached(int direction);
  /** Turns to the other way unless it reached its end or the legs are spent. */
  bool reverse();
  /** A pass of legs from the current σ at \p speed_m_s, \p range_m each way. */
  void begin(double speed_m_s, double range_m);
  /** One sample of a sweep: turns, or ends the pass at a peak or at both ends. */
  void sweep(const SearchFrame& frame);
  /** Without a peak: to the next mirror twin if one is left (hop), else done. */
  void endWithoutPeak();
  /** The velocity of the retrace along path_ to path_[retrace_to_], then hop. */
  Screw retrace(const SearchFrame& frame);
  /** The velocity of (S3) to the current twin; approach once there; when cut short, retrace to
   *  the sweep's pose nearest the twin the first time, done the second. */
  Screw hop(const SearchFrame& frame);
  /** k* of the hop to \p twin: the index of the sweep's pose (path_ up to hop_start_) nearest it. */
  std::size_t nearestSwept(const vpHomogeneousMatrix& twin) const;
  /** ‖D ξ‖ [m]: the D-norm of the screw \p xi (ℓ-scaled rotations, as σ). */
  double normD(const Screw& xi) const;
  /** ‖D log(aM_b)‖ [m]: the D-norm of the screw from \p a to \p b (dt = 1). */
  double distance(const vpHomogeneousMatrix& a, const vpHomogeneousMatrix& b) const;

  PlaneSearchConfig config_;
  Eigen::Matrix<double, 6, 1> D_;  ///< the diagonal of D
  double dt_;                      ///< the frames' period [s]
  double gain_;                    ///< λ of (S3) [1/s]
  MirrorSource mirrors_;
  std::optional<vpHomogeneousMatrix> first_start_;  ///< where the five first converged
  std::vector<vpHomogeneousMatrix> twins_;          ///< mirrorTwins() of first_start_, at the first hop
  int hops_ = 0;
  bool hop_cut_short_ = false;
  SearchPhase phase_ = SearchPhase::approach;
  bool found_ = false, starting_ = false;
  vpHomogeneousMatrix last_wMp_;
  Screw n_ = Screw::Zero();                       ///< last frame's n, sign kept continuous
  double sigma_ = 0, swept_ = 0, leg_swept_ = 0;  ///< σ, ∫|σ̇| dt, and that of the current leg [m]
  bool fine_ = false;                             ///< the second pass, about the first one's peak
  double speed_ = 0, range_ = 0, origin_ = 0;     ///< of the current pass [m/s, m, m]
  int direction_ = 1, legs_ = 0, coarse_legs_ = 0;
  std::array<bool, 2> reached_{};  ///< the sweep reached its end along +n, −n
  Sample best_, coarse_;           ///< the current pass's peak; the first pass's
  std::vector<Sample> samples_;
  std::vector<vpHomogeneousMatrix> path_;      ///< the poses of the sweep since start(), then of the hop
  std::size_t hop_start_ = 0;                  ///< path_'s index where the current hop began
  std::size_t waypoint_ = 0, retrace_to_ = 0;  ///< the retrace's current pose of path_, and its last
  bool retraced_ = false;                      ///< the current hop is the second try
};

}  // namespace usvs
