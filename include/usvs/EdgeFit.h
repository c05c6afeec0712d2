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
 *  gain in spread and little of the tail's weight (docs/accuracy.md).
 *
 *  With profile rank (eq. E_r) the fit reads the ranks of the samples, not their grey levels, so
 *  that it does not depend on the grey map the scanner applied (log compression, gamma, any
 *  monotone curve). U(x) = F_b(g(x) − s (v(x) − v_c)) ∈ [0, 1] is the mid-rank of the grey level
 *  g(x) (whose order is P's) at the pixel nearest to x, less its depth trend, among the samples of
 *  the bright band: the band of band_px on the brighter side of the curve, band_px away from it
 *  (beyond the blurred edge), the dark band likewise on the other side; the bright one is that
 *  whose samples rank above the other's (mean mid-rank of the other among it below 1/2).
 *  s [grey levels per px] is the least-squares slope of the bands' grey levels against the depth
 *  v [px], common to the two bands, each about its own mean (v_c: the curve's centre): the
 *  attenuation a missing or partial TGC leaves, under which a band pooled around the curve ranks
 *  lower at its bottom than at its top and the fit shifts the curve in depth (0.8–1.3 px on a
 *  60 px disc at 0.06 dB per px, tests/test_edge_fit.cpp). The corrected levels are rounded to
 *  whole grey levels.
 *  Fully developed speckle has an exponential power whose mean across a blurred edge is
 *  μ(t) = μ_b s(t), s = ρ + (1 − ρ) Φ_b(t), ρ = μ_d / μ_b, Φ_b rising towards the bright side;
 *  as P(E(μ_b) < E(μ_b s)) = s / (1 + s) for two exponentials, and a monotone map keeps ranks,
 *    E[U](t) = s(t) / (1 + s(t)),  ρ = p / (1 − p),  p the mean of U over the dark band,
 *    Δq = argmin Σ_m Σ_k w_mk (U(x(ψ_m) + t_k e_m) − s_m(t_k) / (1 + s_m(t_k)))²,
 *         Φ_b = Φ(±(t − δ_m)/σ_e) (+ when the bright side is outside),
 *         w = 1 / (Var[U | s] + 0.01),  Var[U | s] = 1 − 2/(1 + s) + 1/(1 + 2s) − (s/(1 + s))²  (eq. E_r)
 *  linearised in δ_m as eq. E (the variance is the exponentials', floored where U is nearly
 *  constant, deep on the dark side). σ_e must be the image's blur of the edge: too sharp a
 *  profile puts the edge on the dark side (for σ_e a third of the blur, by 0.3 blur σ). The
 *  edge lies where the PSF mixes the two powers half and half, Φ_b = 1/2: not where the grey
 *  levels are half-way (biased towards the dark side by the log, 1 σ of the blur at 15 dB:
 *  docs/real_images.md). */
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "usvs/Config.h"
#include "usvs/FourierCurve.h"
#include "usvs/Preprocessing.h"

namespace usvs {

/** F_b of eq. E_r: the mid-rank of each level among the bright band's samples (the fraction
 *  below it, ties counted half), from the band's histogram. P = LUT(g) increases with g
 *  (Preprocessing.h), so the ranks of the grey levels are those of P. A level is a grey level less
 *  its depth trend, g − round(s (v − v_c)), plus kOffset (clamped to 0 .. kLevels − 1). */
struct MidRankTable {
  static constexpr int kOffset = 256, kLevels = 768;
  std::array<double, kLevels> mid{};  ///< the mid-rank of each level
  std::vector<int> shift;             ///< round(s (v − v_c)) of each row v, clamped to ±kOffset
  /** The depth trend \p s [grey levels per px] about row \p v_c [px], for rows 0 .. \p rows − 1. */
  void setTrend(double s, double v_c, int rows);
  /** The level of grey level \p g on row \p row. */
  int level(uchar g, int row) const { return kOffset + g - shift[std::size_t(row)]; }
  /** From the histogram \p count of the bright band's levels, not all zero. */
  void build(const std::array<int, kLevels>& count);
  double operator()(int level) const { return mid[std::size_t(level)]; }
};

/** The edge fit's work buffers, one Gauss–Newton step (4N rays, 2h + 1 coefficients). */
struct EdgeFitData {
  Eigen::VectorXd rho;              ///< ρ(ψ_m) [px], 4N
  MidRankTable rank;                ///< rank: F_b, the mid-ranks among the bright band
  std::vector<std::uint32_t> band;  ///< rank: the bands' samples, packed (EdgeFit::bandSamples)
  double mu_ratio = 0;              ///< rank: ρ = μ_d / μ_b of eq. E_r
  int bright_side = 1;              ///< rank: +1 when the bright band is outside the curve, −1 inside
  Eigen::VectorXd mu, dmu, weight;  ///< rank: E[U](t_k), ∂E[U]/∂δ and w_k of eq. E_r, one per t_k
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

  /** edge_fit.iterations Gauss–Newton steps moving \p curve towards the edges of \p maps
   *  (erf: of P; rank: of the ranks of g), with the local means \p c_in, \p c_out at the curve's
   *  N samples; samples outside the scan region (maps.scan, empty: all) are left out. Stops
   *  early when no ray sees a contrast on the image or the normal equations are singular. */
  void fit(const IntensityMaps& maps, const Eigen::VectorXd& c_in, const Eigen::VectorXd& c_out, FourierCurve& curve);

 private:
  /** The samples of the bands of eq. E_r about \p curve (radii \p rho at the 4N dense angles),
   *  inside and outside it, every step_px along each ray, on the image and its scan region,
   *  packed into \p band (grown as needed): how many. */
  std::size_t bandSamples(const IntensityMaps& maps, const FourierCurve& curve, const Eigen::VectorXd& rho,
                          std::vector<std::uint32_t>& band) const;
  /** The histograms of the levels (MidRankTable) over the bands of eq. E_r about \p curve
   *  (radii \p rho at the 4N dense angles), \p inside and \p outside it, every step_px along
   *  each ray, after the depth trend s of their grey levels into data.rank: the least-squares
   *  slope against their rows common to the two bands, each about its own mean (0 when the rows
   *  do not vary). */
  void bandHistograms(const IntensityMaps& maps, const FourierCurve& curve, const Eigen::VectorXd& rho,
                      EdgeFitData& data, std::array<int, MidRankTable::kLevels>& inside,
                      std::array<int, MidRankTable::kLevels>& outside) const;
  /** The bands of eq. E_r about \p curve into data (rank, mu_ratio, bright_side) and the
   *  profile they give (mu, dmu, weight at the t_k); false when a band holds too few samples or
   *  the two do not differ (ρ ≥ kMaxMuRatio). */
  bool rankBands(const IntensityMaps& maps, const FourierCurve& curve, EdgeFitData& data) const;
  /** The linearised residuals of ray m into data.num(m), data.den(m), from the dense
   *  samples data.rho. */
  void linearise(const IntensityMaps& maps, const Eigen::VectorXd& c_in, const Eigen::VectorXd& c_out,
                 const FourierCurve& curve, EdgeFitData& data) const;
  /** A = Σ_m den_m φ(ψ_m) φ(ψ_m)ᵀ over the 4N dense angles into data.normal ((2h+1)², from
   *  the 4h+1 trigonometric sums of data.den rather than the 4N × (2h+1)² products). */
  void gramOfWeights(EdgeFitData& data) const;
  /** One Gauss–Newton step into data.dq; false when there is nothing to fit. */
  bool gaussNewtonStep(const IntensityMaps& maps, const Eigen::VectorXd& c_in, const Eigen::VectorXd& c_out,
                       const FourierCurve& curve, EdgeFitData& data) const;

  EdgeFitParameters parameters_;
  int h_;
  Eigen::VectorXd t_;         ///< t_k: offsets along a ray [px]
  Eigen::VectorXd Phi_;       ///< Φ(t_k/σ_e)
  Eigen::VectorXd dPhi_;      ///< dΦ(t/σ_e)/dt at t_k [1/px]
  Eigen::MatrixXd dense_2h_;  ///< 4N × (4h+1): the Fourier basis of order 2h on the dense angles
  EdgeFitData data_;
};

}  // namespace usvs
