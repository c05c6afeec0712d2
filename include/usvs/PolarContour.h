#pragma once
/** \file PolarContour.h
 *  The polar Fourier active contour of the paper (Mebarki, Krupa, Collewet, MICCAI 2008,
 *  eqs. 4–7; ../shared/method.md, "Polar active contour") that segments the cross-section
 *  in each B-scan.
 *
 *  The curve, in pixel coordinates (u, v) of the B-scan (eq. 4):
 *    x(θ) = c + ρ(θ)(cos θ, sin θ),  ρ(θ) = q0 + Σ_{k=1..h} q_k cos kθ + q_{k+h} sin kθ,
 *  with the centre c fixed during an evolution and q ∈ R^(2h+1) [px].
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
 *      series of order L (mean_harmonics) along the curve;
 *    - c_in over the whole interior, a constant, in the capture phase of a cold start: a
 *      wide capture range from a far initial circle; only the first capture_harmonics
 *      move then, so that the curve cannot catch on speckle;
 *    - c_in(θ) over a band of width b inside each ray, fitted like c_out, in the
 *      refinement and in tracking.
 *    The fitted means follow slow intensity trends along the boundary (the depth gradient
 *    a partial time-gain compensation leaves), which would otherwise move the half-way
 *    level off the boundary where the trend is strong: a centroid bias in depth, and a
 *    capture of the darker deep tissue by a dark object's contour.
 *
 *  The edge fit (eq. E), after each convergence (edge_fit.iterations Gauss–Newton steps):
 *  the region force above reads J, smoothed over σ_b, at one point per sample, so the
 *  speckle's variance, larger on the bright side of the edge, pulls the crossing towards it,
 *  and the smoothing spreads the edge, which costs precision. The fit matches an erf edge of
 *  width σ_e to the unsmoothed intensity P along M = 4N rays ψ_m = πm/(2N) (about one per
 *  pixel of the boundary):
 *    μ_m(t) = c_in + (c_out − c_in) Φ((t − δ_m)/σ_e),  t the distance along the ray from ρ(ψ_m),
 *    Δq = argmin Σ_m Σ_k w_mk (P(x(ψ_m) + t_k e_m) − μ_m(t_k))²  linearised in δ_m = Σ_j φ_j(ψ_m) Δq_j,
 *    w_mk = 1/(|μ_m(t_k)| + ε |c_out − c_in|)²                                            (eq. E)
 *  on t_k ∈ [−2σ_e, 2σ_e] by 0.5 px, with c_in, c_out the local means of the converged curve
 *  (ε = noise_floor).
 *  The weights follow the speckle's standard deviation (proportional to the mean power),
 *  floored by ε: ε → 0 (the weights of exponential speckle) is unbiased only for an edge that
 *  is exactly an erf, and weighs its dark tail most; ε = 1.5 (the default) keeps most of the
 *  gain in spread and little of the tail's weight (docs/accuracy.md).
 *
 *  Between frames the centre is moved to the curve's centroid and ρ resampled there
 *  (recentre). A curve star-shaped about its current centre (ρ > 0) is always usable: if it
 *  is not star-shaped about the centroid, the centre moves only part of the way. */
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "usvs/BScan.h"
#include "usvs/Config.h"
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
  bool ok() const { return status == ContourStatus::converged; }
};

/** The polar Fourier snake: its state (centre c, coefficients q) and its evolution. */
class PolarContour {
 public:
  /** Equal-area radial samples per ray of the interior mean c_in in the capture phase. */
  static constexpr int kInteriorRings = 4;
  /** Equal-area radial samples per ray of each band mean (c_in and c_out, local means). */
  static constexpr int kBandRings = 2;

  /** \throws InputError when samples < 4·harmonics (contour.samples). */
  explicit PolarContour(const ContourParameters& config);

  /** Sets the curve to the circle of centre \p centre_px and radius \p radius_px [px]. */
  void initCircle(const Eigen::Vector2d& centre_px, double radius_px);

  /** Sets the curve to centre \p centre_px and coefficients \p q (size 2h + 1) [px]. */
  void set(const Eigen::Vector2d& centre_px, const Eigen::VectorXd& q);

  /** Steps (eq. 7, local means, on the smoothed J of \p maps) until the RMS radial motion
   *  √(mean_θ Δρ²) is below tolerance_px, fits the edge (eq. E, on the unsmoothed P), then
   *  checks the result (collapse, image border, contrast, edge support). The curve is left
   *  as reached. */
  ContourReport converge(const IntensityMaps& maps);

  /** Cold start: the capture phase with global means (until the RMS motion is below
   *  capture_tolerance_px), then track(). */
  ContourReport segment(const IntensityMaps& maps);

  /** Tracking: recentre() the previous frame's curve (towards its centroid, as far as it
   *  stays star-shaped), then converge on the new frame (local means). Status
   *  not_star_shaped when the curve crosses its own centre. */
  ContourReport track(const IntensityMaps& maps);

  /** Moves c towards the centroid g of the curve and resamples ρ about the new centre
   *  (exact ray crossings by Newton, projected on the h harmonics). The new centre is
   *  c + t(g − c) for the largest t ∈ {1, ½, ¼, 0} about which the curve is star-shaped
   *  with margin: dφ/dψ ≥ 0.1 for the polar angle φ about the new centre along the curve
   *  parameter ψ, checked on 4N samples. Returns false, leaving the curve as it was, only
   *  when the curve is unusable: ρ ≤ 0 somewhere (it crosses its own centre). */
  bool recentre();

  /** ρ(θ) [px]. */
  double rho(double theta) const;
  const Eigen::Vector2d& centre() const { return centre_; }
  const Eigen::VectorXd& q() const { return q_; }
  int harmonics() const { return h_; }
  /** Angles θ_n = 2πn/N of the contour samples [rad]. */
  const Eigen::VectorXd& angles() const { return theta_; }

  /** The N contour samples x(θ_n) in pixels (u, v). */
  std::vector<Eigen::Vector2d> pointsPx() const;
  /** The N contour samples in the probe plane (x, y) [m]. */
  std::vector<Eigen::Vector2d> pointsProbe(const ImageGeometry& geometry) const;
  /** Centroid of the curve itself (exact quadrature of the polar area integrals) [px]. */
  Eigen::Vector2d centroidPx() const;
  /** Moments of the region the curve encloses, exact (polar integrals of the Fourier
   *  curve, not of the N-gon of its samples, which is ~(2π/N)²/6 smaller: −0.16 % of the
   *  area at N = 64), in pixel coordinates [px^(2+i+j)]. */
  Moments momentsPx() const;
  /** The same moments in the probe plane [m^(2+i+j)]. */
  Moments momentsProbe(const ImageGeometry& geometry) const;
  /** Fraction of each pixel inside the curve (its 4N-gon, 4 × 4 supersampled), for overlaps. */
  FloatImage coverage(const ImageGeometry& geometry) const;

 private:
  /** Which region means the force balances: c_in over the interior (capture) or in a band (local); see the file
   * comment. */
  enum class Means { capture, local };

  /** Steps until the RMS radial motion is below \p tolerance_px or max_iterations;
   *  returns the steps taken, \p moving whether the last one was above tolerance. */
  int evolve(const FloatImage& J, Means means, double tolerance_px, bool& moving);
  /** One semi-implicit step with the given means; returns the RMS radial motion [px]. */
  double step(const FloatImage& J, Means means);
  /** edge_fit.iterations Gauss–Newton steps of the edge fit (eq. E) on \p maps. */
  void fitEdge(const IntensityMaps& maps);
  /** A = Σ_m w_m φ(ψ_m) φ(ψ_m)ᵀ over the 4N dense angles ((2h+1)², from the 4h+1
   *  trigonometric sums of \p w rather than the 4N × (2h+1)² products). */
  void gramOfWeights(const Eigen::VectorXd& w, Eigen::MatrixXd& A) const;
  /** The radial offsets b(θ_n) of the half-way level inside the curve (eq. B) into offset_,
   *  for rho_ [px]: b = ½σ_b²κ/cos γ, κ the curvature of the curve, γ the angle between
   *  its normal and the ray; clamped to [−σ_b, σ_b]. */
  void halfLevelOffsets() const;
  /** The means c_in(θ_n), c_out(θ_n) into cin_, cout_ (N each), for rho_. */
  void regionMeans(const FloatImage& J, Means means) const;
  /** Fraction of samples where J one half-band inside and outside differ with the sign
   *  of c_in − c_out. */
  double edgeSupport(const FloatImage& J, double polarity) const;
  /** The polarity sign(c_in − c_out) the force uses: measured, or fixed by contrast. */
  double polarity(double c_in, double c_out) const;
  /** ρ(ψ) and dρ/dψ [px, px/rad] at any angle (complex recurrence of e^(ikψ)). */
  void evaluate(double psi, double& rho, double& drho) const;
  /** Distance from \p c along the unit ray \p e to the curve, the crossing refined by
   *  Newton from the curve parameter \p psi [px]. */
  double rayToCurve(const Eigen::Vector2d& c, const Eigen::Vector2d& e, double psi) const;
  /** Whether the curve is star-shaped about \p c with margin (recentre()), from the dense
   *  samples rho_dense_, drho_dense_. */
  bool starShapedAbout(const Eigen::Vector2d& c) const;
  /** ρ about the new centre \p c on the N rays θ_n, the curve being star-shaped about it. */
  Eigen::VectorXd resampleAbout(const Eigen::Vector2d& c) const;
  ContourReport check(const FloatImage& J, int iterations, bool moving) const;
  /** Moments of the enclosed region, the curve scaled by \p scale about its centre and the
   *  centre placed at \p origin (pixels: 1, c; probe plane: pixel_m, c in metres). */
  Moments momentsAbout(const Eigen::Vector2d& origin, double scale) const;

  ContourParameters config_;
  int h_, n_;
  Eigen::VectorXd theta_;            ///< θ_n, N
  Eigen::MatrixXd basis_;            ///< N × (2h+1): φ_j(θ_n)
  Eigen::MatrixXd dense_;            ///< 4N × (2h+1): φ_j(ψ_m), ψ_m = 2πm/(4N)
  Eigen::MatrixXd dense_d_;          ///< 4N × (2h+1): dφ_j/dψ (ψ_m)
  Eigen::MatrixXd basis_d_;          ///< N × (2h+1): dφ_j/dθ (θ_n)
  Eigen::MatrixXd basis_dd_;         ///< N × (2h+1): d²φ_j/dθ² (θ_n)
  Eigen::MatrixXd mean_basis_;       ///< N × (2L+1): the Fourier basis of order L of the local means
  Eigen::MatrixXd mean_projection_;  ///< (2L+1) × N: least-squares coefficients of N values in mean_basis_
  double blur_variance_;             ///< σ_b² = psf_sigma_px² + smoothing_px² [px²] (eq. B)
  Eigen::VectorXd edge_t_;           ///< t_k: the edge fit's offsets along a ray [px]
  Eigen::VectorXd edge_Phi_;         ///< Φ(t_k/σ_e)
  Eigen::VectorXd edge_dPhi_;        ///< dΦ(t/σ_e)/dt at t_k [1/px]
  Eigen::VectorXd c_over_tau_;       ///< C_j/τ
  Eigen::VectorXd lhs_;              ///< C_j/τ + K_j
  Eigen::Vector2d centre_{0, 0};
  Eigen::VectorXd q_;
  // Work buffers (no allocation per step).
  mutable Eigen::VectorXd rho_, drho_, ddrho_, offset_, force_, Q_, cin_, cout_, rho_dense_, drho_dense_;
  // The edge fit's rays are the dense angles ψ_m of dense_ (4N).
  Eigen::VectorXd edge_num_, edge_den_;  ///< per ray: Σ_k w r ∂μ/∂δ, Σ_k w (∂μ/∂δ)²
  Eigen::MatrixXd dense_2h_;             ///< 4N × (4h+1): the Fourier basis of order 2h on the same angles
  mutable Eigen::VectorXd edge_sums_;    ///< 4h+1 trigonometric sums of gramOfWeights()
  Eigen::MatrixXd edge_normal_;          ///< dense_ᵀ diag(den) dense_ + ridge
  Eigen::VectorXd edge_rhs_;             ///< dense_ᵀ num
  Eigen::LLT<Eigen::MatrixXd> edge_llt_;
};

}  // namespace usvs
