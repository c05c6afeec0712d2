#pragma once
/** \file FourierCurve.h
 *  The polar Fourier curve of the paper (Mebarki, Krupa, Collewet, MICCAI 2008, eq. 4;
 *  ../shared/method.md, "Polar active contour"): the geometry the snake (PolarContour.h)
 *  evolves, in pixel coordinates (u, v) of the B-scan:
 *    x(θ) = c + ρ(θ)(cos θ, sin θ),  ρ(θ) = q0 + Σ_{k=1..h} q_k cos kθ + q_{k+h} sin kθ,
 *  with centre c [px] and coefficients q ∈ R^(2h+1) [px], φ_j(θ) ∈ {1, cos kθ, sin kθ}.
 *  Two sets of angles:
 *  - the N samples θ_n = 2πn/N (N ≥ 4h) the snake's force is projected on (basis N × (2h+1)
 *    with its first and second derivatives);
 *  - the 4N dense angles ψ_m = 2πm/(4N), on which every trigonometric polynomial in ρ of
 *    degree ≤ 5h + 3 < 4N integrates exactly by the rectangle rule: the moments
 *      M_pq = ∮ ρ^(p+q+2)/(p+q+2) cos^p ψ sin^q ψ dψ  (about c, p + q ≤ 3),
 *    the centroid, the star-shape test and the resampling of recentre().
 *  Between frames the centre is moved to the curve's centroid and ρ resampled there
 *  (recentre): a curve star-shaped about its current centre (ρ > 0) is always usable; if it
 *  is not star-shaped about the centroid, the centre moves only part of the way. */
#include <vector>

#include <Eigen/Core>

#include "usvs/BScan.h"
#include "usvs/Moments.h"

namespace usvs {

/** The M × (2p+1) Fourier basis φ_j(ψ_m) = 1, cos kψ_m (k = 1..p), sin kψ_m (k = 1..p) on
 *  the M angles ψ_m = 2πm/M; with \p derivative, dφ_j/dψ instead. */
Eigen::MatrixXd fourierBasis(int M, int p, bool derivative);

/** ρ(c, q) with h harmonics, its bases on the N samples and the 4N dense angles. */
class FourierCurve {
 public:
  /** ρ and dρ/dψ on the 4N dense angles ψ_m [px, px/rad]. */
  struct DenseSamples {
    Eigen::VectorXd rho, drho;
  };

  /** The curve ρ = 0 about (0, 0) with \p harmonics h and \p samples N (N ≥ 4h for the
   *  exact quadratures). */
  FourierCurve(int harmonics, int samples);

  /** Sets the curve to the circle of centre \p centre_px and radius \p radius_px [px]. */
  void initCircle(const Eigen::Vector2d& centre_px, double radius_px);
  /** Sets the curve to centre \p centre_px and coefficients \p q (size 2h + 1) [px]. */
  void set(const Eigen::Vector2d& centre_px, const Eigen::VectorXd& q);
  /** q ← q + Δq, the centre fixed. */
  void displace(const Eigen::VectorXd& dq) { q_ += dq; }

  /** Moves c towards the centroid g of the curve and resamples ρ about the new centre
   *  (exact ray crossings by Newton, projected on the h harmonics). The new centre is
   *  c + t(g − c) for the largest t ∈ {1, ½, ¼, 0} about which the curve is star-shaped
   *  with margin: dφ/dψ ≥ 0.1 for the polar angle φ about the new centre along the curve
   *  parameter ψ, checked on the 4N dense angles. Returns false, leaving the curve as it
   *  was, only when the curve is unusable: ρ ≤ 0 somewhere (it crosses its own centre). */
  bool recentre();

  int harmonics() const { return h_; }
  /** N, the number of samples θ_n. */
  int samples() const { return n_; }
  const Eigen::Vector2d& centre() const { return centre_; }
  const Eigen::VectorXd& q() const { return q_; }
  /** Angles θ_n = 2πn/N of the samples [rad]. */
  const Eigen::VectorXd& angles() const { return theta_; }
  /** N × (2h+1): φ_j(θ_n); columns 1 and h + 1 are cos θ_n and sin θ_n. */
  const Eigen::MatrixXd& basis() const { return basis_; }
  /** N × (2h+1): dφ_j/dθ (θ_n). */
  const Eigen::MatrixXd& basisD() const { return basis_d_; }
  /** N × (2h+1): d²φ_j/dθ² (θ_n). */
  const Eigen::MatrixXd& basisDD() const { return basis_dd_; }
  /** 4N × (2h+1): φ_j(ψ_m); columns 1 and h + 1 are cos ψ_m and sin ψ_m. */
  const Eigen::MatrixXd& dense() const { return dense_; }

  /** ρ(θ) [px]. */
  double rho(double theta) const;
  /** ρ(ψ) and dρ/dψ [px, px/rad] at any angle (complex recurrence of e^(ikψ)). */
  void evaluate(double psi, double& rho, double& drho) const;
  /** √(mean_θ Δρ²) of a change \p dq of q, by Parseval: √(Δq0² + ½ Σ_k Δq_k²) [px]. */
  static double rmsRadial(const Eigen::VectorXd& dq);

  /** The N samples x(θ_n) in pixels (u, v). */
  std::vector<Eigen::Vector2d> pointsPx() const;
  /** The N samples in the probe plane (x, y) [m]. */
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
  /** ρ and dρ/dψ on the dense angles into \p s. */
  void sampleDense(DenseSamples& s) const;
  /** Whether the curve is star-shaped about \p c with margin (recentre()), from its dense
   *  samples \p s. */
  bool starShapedAbout(const Eigen::Vector2d& c, const DenseSamples& s) const;
  /** ρ about the new centre \p c on the N rays θ_n, the curve (dense samples \p s) being
   *  star-shaped about it. */
  Eigen::VectorXd resampleAbout(const Eigen::Vector2d& c, const DenseSamples& s) const;
  /** Distance from \p c along the unit ray \p e to the curve, the crossing refined by
   *  Newton from the curve parameter \p psi [px]. */
  double rayToCurve(const Eigen::Vector2d& c, const Eigen::Vector2d& e, double psi) const;
  /** Moments of the enclosed region, the curve scaled by \p scale about its centre and the
   *  centre placed at \p origin (pixels: 1, c; probe plane: pixel_m, c in metres). */
  Moments momentsAbout(const Eigen::Vector2d& origin, double scale) const;

  int h_, n_;
  Eigen::VectorXd theta_;     ///< θ_n, N
  Eigen::MatrixXd basis_;     ///< N × (2h+1): φ_j(θ_n)
  Eigen::MatrixXd basis_d_;   ///< N × (2h+1): dφ_j/dθ (θ_n)
  Eigen::MatrixXd basis_dd_;  ///< N × (2h+1): d²φ_j/dθ² (θ_n)
  Eigen::MatrixXd dense_;     ///< 4N × (2h+1): φ_j(ψ_m)
  Eigen::MatrixXd dense_d_;   ///< 4N × (2h+1): dφ_j/dψ (ψ_m)
  Eigen::Vector2d centre_{0, 0};
  Eigen::VectorXd q_;
  DenseSamples dense_samples_;  ///< recentre()'s work buffers
};

}  // namespace usvs
