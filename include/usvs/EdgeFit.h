#pragma once
/** \file EdgeFit.h
 *  The edge fit (eq. E) after each convergence of the snake (PolarContour.h): the snake's
 *  region force reads J, smoothed over σ_b, at one point per sample, so the speckle's
 *  variance, larger on the bright side of the edge, pulls the crossing towards it, and the
 *  smoothing spreads the edge, which costs precision. The fit matches an erf edge of width
 *  σ_e [px] to the unsmoothed intensity P along the M = 4N dense rays ψ_m = πm/(2N) of the
 *  FourierCurve (about one per pixel of the boundary):
 *    μ_m(t) = c_in + (c_out − c_in) Φ((t − δ_m)/σ_e),  t the distance along the ray from ρ(ψ_m) [px],
 *    Δq = argmin Σ_m Σ_k w_mk (P(x(ψ_m) + t_k e_m) − μ_m(t_k))²  linearised in δ_m = Σ_j φ_j(ψ_m) Δq_j,
 *    w_mk = 1/(|μ_m(t_k)| + ε |c_out − c_in|)²                                            (eq. E)
 *  on t_k ∈ [−2σ_e, 2σ_e] (rounded out to whole steps) by step_px (0.1 mm), with c_in, c_out
 *  the snake's local means at the sample nearest to each ray (ε = noise_floor). Gauss–Newton,
 *  edge_fit.iterations steps, each at most 1 px RMS of radial motion.
 *  The weights follow the speckle's standard deviation (proportional to the mean power),
 *  floored by ε: ε → 0 (the weights of exponential speckle) is unbiased only for an edge that
 *  is exactly an erf, and weighs its dark tail most; ε = 1.5 (the default) keeps most of the
 *  gain in spread and little of the tail's weight (docs/accuracy.md). */
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "usvs/Config.h"
#include "usvs/FourierCurve.h"

namespace usvs {

/** The edge fit's work buffers, one Gauss–Newton step (4N rays, 2h + 1 coefficients). */
struct EdgeFitData {
  Eigen::VectorXd rho;              ///< ρ(ψ_m) [px], 4N
  Eigen::VectorXd num, den;         ///< per ray: Σ_k w r ∂μ/∂δ, Σ_k w (∂μ/∂δ)², 4N
  Eigen::VectorXd sums;             ///< the 4h+1 trigonometric sums Σ_m den_m φ_j(ψ_m), j ≤ 2h
  Eigen::MatrixXd normal;           ///< A = Σ_m den_m φ(ψ_m) φ(ψ_m)ᵀ + ridge, (2h+1)²
  Eigen::VectorXd rhs;              ///< Σ_m num_m φ(ψ_m), 2h+1
  Eigen::VectorXd dq;               ///< the step Δq [px], 2h+1
  Eigen::LLT<Eigen::MatrixXd> llt;  ///< Cholesky factor of normal
};

/** The erf edge least-squares fit (eq. E) of a FourierCurve to the unsmoothed intensity. */
class EdgeFit {
 public:
  /** The profile Φ(t_k/σ_e) of \p parameters for a curve of \p harmonics h and \p samples N. */
  EdgeFit(const EdgeFitParameters& parameters, int harmonics, int samples);

  /** edge_fit.iterations Gauss–Newton steps moving \p curve towards the edges of \p P, with
   *  the local means \p c_in, \p c_out at the curve's N samples; samples outside the scan
   *  region \p scan (BScan::scan, empty: all) are left out. Stops early when no ray
   *  sees a contrast on the image or the normal equations are singular. */
  void fit(const cv::Mat1f& P, const cv::Mat1b& scan, const Eigen::VectorXd& c_in, const Eigen::VectorXd& c_out,
           FourierCurve& curve);

 private:
  /** The linearised residuals of ray m into data.num(m), data.den(m), from the dense
   *  samples data.rho. */
  void linearise(const cv::Mat1f& P, const cv::Mat1b& scan, const Eigen::VectorXd& c_in, const Eigen::VectorXd& c_out,
                 const FourierCurve& curve, EdgeFitData& data) const;
  /** A = Σ_m den_m φ(ψ_m) φ(ψ_m)ᵀ over the 4N dense angles into data.normal ((2h+1)², from
   *  the 4h+1 trigonometric sums of data.den rather than the 4N × (2h+1)² products). */
  void gramOfWeights(EdgeFitData& data) const;
  /** One Gauss–Newton step into data.dq; false when there is nothing to fit. */
  bool gaussNewtonStep(const cv::Mat1f& P, const cv::Mat1b& scan, const Eigen::VectorXd& c_in,
                       const Eigen::VectorXd& c_out, const FourierCurve& curve, EdgeFitData& data) const;

  EdgeFitParameters parameters_;
  int h_;
  Eigen::VectorXd t_;         ///< t_k: offsets along a ray [px]
  Eigen::VectorXd Phi_;       ///< Φ(t_k/σ_e)
  Eigen::VectorXd dPhi_;      ///< dΦ(t/σ_e)/dt at t_k [1/px]
  Eigen::MatrixXd dense_2h_;  ///< 4N × (4h+1): the Fourier basis of order 2h on the dense angles
  EdgeFitData data_;
};

}  // namespace usvs
