#pragma once
/** \file PolarContour.h
 *  The snake of the paper (Mebarki, Krupa, Collewet, MICCAI 2008, eqs. 4–7;
 *  ../shared/method.md, "Polar active contour") that segments the cross-section in each
 *  B-scan: the evolution of a polar Fourier curve (FourierCurve.h, eq. 4)
 *    x(θ) = c + ρ(θ)(cos θ, sin θ),  ρ(θ) = q0 + Σ_{k=1..h} q_k cos kθ + q_{k+h} sin kθ,
 *  in pixel coordinates, the centre c fixed during an evolution, q ∈ R^(2h+1) [px], sampled
 *  at N angles θ_n.
 *  It evolves by C q̇ + K q = Q(q) (eq. 7), integrated semi-implicitly with step τ:
 *    (C/τ + K) q⁺ = (C/τ) q + Q(q), elementwise,
 *  - C_j = ∫φ_j² dθ (2π for q0, π otherwise): unit viscosity, so Q_j/C_j is the Fourier
 *    coefficient of the radial speed;
 *  - K diagonal and constant (eq. 5–6): from E_int = ∫ (α_s/2)|x'|² + (β_s/2)|x''|² dθ plus
 *    the area term λ_a·S, with |x'|² = ρ'² + ρ², |x''|² = (ρ'' − ρ)² + 4ρ'² and
 *    S = π(q0² + ½ Σ q_k² + q_{k+h}²):
 *      K_0 = 2π(α_s + β_s + λ_a),
 *      K_k = π(α_s(1 + k²) + β_s((k² + 1)² + 4k²) + λ_a)   for q_k and q_{k+h};
 *  - Q_j = Σ_n F(x(θ_n)) φ_j(θ_n) 2π/N: the Fourier projection over N samples of a
 *    region (Chan–Vese-like) force along the ray, which pushes outward where the
 *    intensity looks like the inside and inward where it looks like the outside:
 *      F(θ) = w (J(x(θ) − b(θ)) − m(θ)) / Δ(θ), clamped to [−8w, 8w],  m = (c_in + c_out)/2,
 *      Δ = |c_in − c_out| (at least half its mean along the curve), F = −w off the image.
 *    Zero where J is half-way between the two means: on the true boundary of the power
 *    image (Preprocessing.h) where it is straight. Either contrast (dark object, bright object) works.
 *    J is read at x(θ) − b(θ)(cos θ, sin θ), inside the curve by
 *      b = ½ σ_b² κ / cos γ,   σ_b² = psf_sigma_px² + smoothing_px²                 (eq. B)
 *    (κ the curvature of the curve, > 0 where convex; γ the angle between its normal and
 *    the ray): a curved boundary blurred by a Gaussian of std σ_b has its half-way level
 *    ½σ_b²κ inside along the normal (the median of n + ½κt², n, t ~ N(0, σ_b²)). Without b the
 *    contour of a convex section would be ~σ_b²/R too small (docs/accuracy.md).
 *    Two kinds of means, both a gap of 2σ + 1 px away from the curve (σ = smoothing_px):
 *    - c_out(θ) over a band of width b outside each ray, least-squares fitted by a Fourier
 *      series of order L (mean_harmonics) along the curve; in the capture phase the band is
 *      max(b, capture_band_ratio · q0) wide (q0 the mean radius), so that a seed circle well
 *      inside a large object (a heart chamber from a click) still reads the wall beyond it,
 *      and the series' order is min(L_c, L) (capture_mean_harmonics): a curve far from the
 *      boundary must not follow the structures its wide band reads (a chamber's
 *      trabeculations), where the converged curve's means must follow a faint wall (a septum);
 *    - c_in over the whole interior, a constant, in the capture phase of a cold start: a
 *      wide capture range from a far initial circle; only the first capture_harmonics
 *      move then, so that the curve cannot catch on speckle;
 *    - c_in(θ) over a band of width b inside each ray, fitted like c_out, in the
 *      refinement and in tracking.
 *    The fitted means follow slow intensity trends along the boundary (the depth gradient
 *    a partial time-gain compensation leaves), which would otherwise move the half-way
 *    level off the boundary where the trend is strong: a centroid bias in depth, and a
 *    capture of the darker deep tissue by a dark object's contour.
 *  After each convergence the edge fit (EdgeFit.h, eq. E) refines the curve on the
 *  unsmoothed intensity, with the local means of the converged curve: that fitted curve is
 *  the measurement (curve()), while the next frame is tracked from the snake's own curve
 *  (snake()). */
#include <string>
#include <vector>

#include <Eigen/Core>

#include "usvs/BScan.h"
#include "usvs/Config.h"
#include "usvs/EdgeFit.h"
#include "usvs/FourierCurve.h"
#include "usvs/Moments.h"
#include "usvs/Preprocessing.h"

namespace usvs {

/** Outcome of a segmentation: converged, or why the contour must not be used. */
enum class ContourStatus {
  converged,         ///< a valid contour
  not_converged,     ///< still moving after max_iterations steps
  collapsed,         ///< mean radius below min_radius_px, or a radius ≤ 0
  left_image,        ///< part of the contour lies on (within 1 px of) or beyond the image border
  low_contrast,      ///< inside/outside contrast below min_contrast_db, or of the wrong polarity
  weak_edge,         ///< too few samples see a local edge (fraction below min_edge_support)
  not_star_shaped,   ///< the curve crosses its own centre (ρ ≤ 0 somewhere): no polar curve to re-centre
  no_initial_circle  ///< no object to start from: the automatic initialisation found no candidate region
};

/** Name of a status, as in messages and JSON (e.g. "not_converged"). */
const char* toString(ContourStatus status);

/** What converge() or track() found. */
struct ContourReport {
  ContourStatus status = ContourStatus::not_converged;
  std::string message;      ///< for a person: what failed, with the measured value
  int iterations = 0;       ///< steps taken
  double contrast_db = 0;   ///< mean intensity inside over outside [dB] (< 0: dark object)
  double edge_support = 0;  ///< fraction of samples with a local edge of the object's polarity
  /** Some step read the maps beyond IntensityMaps::region: the result is not that of the
   *  whole frame, and the frame must be segmented again on maps of the whole frame. */
  bool outside_region = false;
  bool ok() const { return status == ContourStatus::converged; }
};

/** The polar Fourier snake: its curve (centre c, coefficients q) and its evolution. */
class PolarContour {
 public:
  /** Equal-area radial samples per ray of the interior mean c_in in the capture phase. */
  static constexpr int kInteriorRings = 4;
  /** Equal-area radial samples per ray of each band mean (c_in and c_out, local means). */
  static constexpr int kBandRings = 2;

  /** The work buffers of a step, on the N samples θ_n (Q on the 2h + 1 coefficients). */
  struct Workspace {
    Eigen::VectorXd rho, drho, ddrho;  ///< ρ, dρ/dθ, d²ρ/dθ² [px, px/rad, px/rad²]
    Eigen::VectorXd offset;            ///< b, the half-level offset inside the curve (eq. B) [px]
    Eigen::VectorXd cin, cout;         ///< the region means c_in, c_out [intensity of J]
    Eigen::VectorXd force;             ///< F, the region force along the ray [px per step]
    Eigen::VectorXd Q;                 ///< Q_j, its Fourier projection
    bool left_region = false;          ///< a step read the maps beyond their region
  };

  /** \throws InputError when samples < 4·harmonics (contour.samples). */
  explicit PolarContour(const ContourParameters& config);

  /** Sets the curve (and the snake's state) to the circle of centre \p centre_px and radius
   *  \p radius_px [px]. */
  void initCircle(const Eigen::Vector2d& centre_px, double radius_px) {
    curve_.initCircle(centre_px, radius_px);
    keepSnake();
  }
  /** Sets the curve (and the snake's state) to centre \p centre_px and coefficients \p q
   *  (size 2h + 1) [px]. */
  void set(const Eigen::Vector2d& centre_px, const Eigen::VectorXd& q) {
    curve_.set(centre_px, q);
    keepSnake();
  }

  /** Steps (eq. 7, local means, on the smoothed J of \p maps) until the RMS radial motion
   *  √(mean_θ Δρ²) is below tolerance_px, keeps that curve as the snake's state, fits the
   *  edge (eq. E, on the unsmoothed P), then checks the result (collapse, image border,
   *  contrast, edge support). curve() is the fitted curve: the measurement. */
  ContourReport converge(const IntensityMaps& maps);

  /** Cold start: the capture phase with global means (until the RMS motion is below
   *  capture_tolerance_px), then track(). */
  ContourReport segment(const IntensityMaps& maps);

  /** Tracking: recentre() the snake's state of the previous frame (the curve as the
   *  evolution left it, before the edge fit: the fit refines each frame's measurement but is
   *  never fed back, so that the tracked curve does not depend on the path the frames took),
   *  towards its centroid as far as it stays star-shaped, then converge on the new frame
   *  (local means). Status not_star_shaped when the curve crosses its own centre. */
  ContourReport track(const IntensityMaps& maps);

  /** The pixels of the maps the contour reads (J in the bands, P in the erf edge fit) while
   *  its curve moves by at most \p margin_px [px] from where it is: the bounding box of the
   *  curve's samples pushed out by the reach of its reads and the margin, and of its centre.
   *  The region of interest of the next frame's maps (Preprocessor::intensity). */
  cv::Rect reach(double margin_px) const;

  /** A curve's state: its centre and coefficients q (size 2h + 1) [px]. */
  struct CurveState {
    Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
    Eigen::VectorXd q;
  };
  /** The snake's state: the curve as the last evolution left it, before the edge fit; what
   *  track() starts from. */
  const CurveState& snake() const { return snake_; }
  /** Makes \p snake the state track() starts from (a snake() kept before a track() to redo). */
  void setSnake(const CurveState& snake) { snake_ = snake; }

  /** FourierCurve::recentre(): false when the curve crosses its own centre. */
  bool recentre() { return curve_.recentre(); }

  /** The curve (FourierCurve.h); the accessors below are its own. */
  const FourierCurve& curve() const { return curve_; }
  double rho(double theta) const { return curve_.rho(theta); }
  const Eigen::Vector2d& centre() const { return curve_.centre(); }
  const Eigen::VectorXd& q() const { return curve_.q(); }
  int harmonics() const { return curve_.harmonics(); }
  const Eigen::VectorXd& angles() const { return curve_.angles(); }
  std::vector<Eigen::Vector2d> pointsPx() const { return curve_.pointsPx(); }
  std::vector<Eigen::Vector2d> pointsProbe(const ImageGeometry& geometry) const { return curve_.pointsProbe(geometry); }
  Eigen::Vector2d centroidPx() const { return curve_.centroidPx(); }
  Moments momentsPx() const { return curve_.momentsPx(); }
  Moments momentsProbe(const ImageGeometry& geometry) const { return curve_.momentsProbe(geometry); }
  FloatImage coverage(const ImageGeometry& geometry) const { return curve_.coverage(geometry); }

 private:
  /** Which region means the force balances: c_in over the interior (capture) or in a band
   *  (local); see the file comment. */
  enum class Means { capture, local };

  /** Steps until the RMS radial motion is below \p tolerance_px or max_iterations;
   *  returns the steps taken, \p moving whether the last one was above tolerance. */
  int evolve(const IntensityMaps& maps, Means means, double tolerance_px, bool& moving);
  /** reach() for the radii \p rho (N) of the samples. */
  cv::Rect reachOf(const Eigen::VectorXd& rho, double margin_px) const;
  /** track() after the workspace's left_region is cleared (by segment() or track()). */
  ContourReport recentreAndConverge(const IntensityMaps& maps);
  /** One semi-implicit step with the given means; returns the RMS radial motion [px]. */
  double step(const IntensityMaps& maps, Means means);
  /** ρ(θ_n) into work.rho [px]. */
  void sampleRho(Workspace& work) const;
  /** The radial offsets b(θ_n) of the half-way level inside the curve (eq. B) into
   *  work.offset, for work.rho [px]: b = ½σ_b²κ/cos γ, κ the curvature of the curve, γ the
   *  angle between its normal and the ray; clamped to [−σ_b, σ_b]. */
  void halfLevelOffsets(Workspace& work) const;
  /** The means c_in(θ_n), c_out(θ_n) into work.cin, work.cout, for work.rho. */
  void regionMeans(const IntensityMaps& maps, Means means, Workspace& work) const;
  /** The region force F(θ_n) into work.force, from work.rho, offset, cin, cout. */
  void regionForce(const IntensityMaps& maps, Workspace& work) const;
  /** Q_j = Σ_n F(θ_n) φ_j(θ_n) 2π/N into work.Q; in the capture phase only q0 and the first
   *  capture_harmonics keep their Q. */
  void projectForce(Means means, Workspace& work) const;
  /** q ← q⁺ of (C/τ + K) q⁺ = (C/τ) q + Q, the motion limited to w RMS; returns the RMS
   *  radial motion [px]. */
  double semiImplicitStep(const Eigen::VectorXd& Q);
  /** Keeps the curve's centre and q as the snake's state. */
  void keepSnake() {
    snake_.centre_px = curve_.centre();
    snake_.q = curve_.q();
  }
  /** Fits the edge (eq. E) on the unsmoothed P with the local means of the curve. */
  void fitEdge(const IntensityMaps& maps);
  /** Fraction of samples where J one half-band inside and outside differ with the sign
   *  of c_in − c_out, for work.rho. */
  double edgeSupport(const IntensityMaps& maps, double polarity, const Workspace& work) const;
  /** The polarity sign(c_in − c_out) the force uses: measured, or fixed by contrast. */
  double polarity(double c_in, double c_out) const;
  /** The status of the curve reached after \p iterations steps (\p moving: the last one
   *  above tolerance). */
  ContourReport check(const IntensityMaps& maps, int iterations, bool moving, Workspace& work) const;

  ContourParameters config_;
  FourierCurve curve_;  ///< the measured curve: the snake's, then its edge fit
  CurveState snake_;    ///< the snake's state: the curve as the last evolution left it, before the edge fit
  EdgeFit edge_fit_;
  /** The least-squares fit of N values along the curve by a Fourier series of a given order. */
  struct MeanFit {
    Eigen::MatrixXd basis;       ///< N × (2L+1): the Fourier basis of order L
    Eigen::MatrixXd projection;  ///< (2L+1) × N: least-squares coefficients of N values in basis
    MeanFit(int samples, int order);
    /** Replaces \p values by their fit. */
    void apply(Eigen::VectorXd& values) const { values = basis * (projection * values); }
  };
  MeanFit local_means_;         ///< of order L (mean_harmonics): c_in(θ), c_out(θ) after the capture
  MeanFit capture_means_;       ///< of order min(L_c, L) (capture_mean_harmonics): c_out(θ) in the capture phase
  double blur_variance_;        ///< σ_b² = psf_sigma_px² + smoothing_px² [px²] (eq. B)
  Eigen::VectorXd c_over_tau_;  ///< C_j/τ
  Eigen::VectorXd lhs_;         ///< C_j/τ + K_j
  Workspace work_;
};

}  // namespace usvs
