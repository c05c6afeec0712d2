#pragma once
/** \file Moments.h
 *  Image moments of a cross-section and the five visual features s = (xg, yg, α, a, l1)
 *  (../shared/method.md, "Features"). All quantities are metric, in the probe plane. */
#include <array>
#include <vector>

#include <Eigen/Core>

#include "usvs/BScan.h"

namespace usvs {

/** Binomial coefficient C(n, k) for 0 ≤ k ≤ n ≤ 3, the moments' highest order (the expansions
 *  of translated and centred moments). */
double binomial(int n, int k);

/** Signed area ½∮(x dy − y dx) of a closed polygon [m²]: positive when it turns
 *  counter-clockwise in (x, y) (on screen, with y pointing down: clockwise). */
double signedArea(const std::vector<Eigen::Vector2d>& xy);

/** Raw moments m_ij = ∬_S x^i y^j dx dy of a planar region S, i + j ≤ 3 [m^(2+i+j)]
 *  (order 3 for the sixth feature, SkewInvariant.h). */
struct Moments {
  double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m11 = 0, m02 = 0;
  double m30 = 0, m21 = 0, m12 = 0, m03 = 0;

  /** m_ij for i + j ≤ 3; 0 for a negative index or a higher order. */
  double raw(int i, int j) const;
  /** Centred moments μ20, μ11, μ02 [m⁴]: μ_ij = ∬ (x − xg)^i (y − yg)^j. */
  double mu20() const { return m20 - m10 * m10 / m00; }
  double mu11() const { return m11 - m10 * m01 / m00; }
  double mu02() const { return m02 - m01 * m01 / m00; }
  /** Centred moment μ_pq of any order p + q ≤ 3 [m^(2+p+q)] (binomial expansion about (xg, yg)). */
  double mu(int p, int q) const;
  /** The moments of the region translated by \p t [m] (binomial expansion), e.g. from
   *  moments about a curve's centre to moments about the frame's origin. */
  Moments translated(const Eigen::Vector2d& t) const;

  /** Exact moments of a simple polygon by Green's theorem (shoelace-type sums);
   *  either orientation, up to order 3. Vertices in metres, probe plane. */
  static Moments ofPolygon(const std::vector<Eigen::Vector2d>& xy);
  /** Moments of a coverage image (each pixel's value in [0, 1] is the fraction of
   *  its area inside S); a pixel counts as a uniform square, so its own moments are
   *  included: per unit weight s²/12 in m20, m02; x·s²/4 in m30, y·s²/12 in m21, and alike. */
  static Moments ofCoverage(const FloatImage& coverage);
};

/** The sixth feature, the skew invariant ς = |c21| / a^(5/2) = √((μ30 + μ12)² + (μ21 + μ03)²) / a^(5/2)
 *  [1]: √φ4 of Hu's fourth invariant of the normalised centred moments, invariant to the
 *  in-plane motions and to scale; 0 for a centrally symmetric section (every ellipse).
 *  docs/sixth_feature.md says why this one. */
double skewInvariant(const Moments& m);

/** The five features s = (xg, yg, α, a, l1), SI units:
 *  xg, yg [m] centroid; α [rad] orientation, ½ atan2(2μ11, μ20 − μ02) ∈ (−π/2, π/2];
 *  a [m²] area; l1 [m] major semi-axis of the equivalent ellipse,
 *  sqrt(2(μ20 + μ02 + sqrt((μ20 − μ02)² + 4μ11²)) / a). */
struct Features {
  static constexpr int size = 5;
  static constexpr int max_size = 6;
  double xg = 0, yg = 0, alpha = 0, a = 0, l1 = 0;
  double skew = 0;  ///< the sixth feature ς (skewInvariant()), used with servo.features six

  static Features of(const Moments& m);
  Eigen::Matrix<double, 5, 1> vector() const { return {xg, yg, alpha, a, l1}; }
  static Features fromVector(const Eigen::Matrix<double, 5, 1>& s) { return {s(0), s(1), s(2), s(3), s(4)}; }
  /** (xg, yg, α, a, l1) for \p count 5, (xg, yg, α, a, l1, ς) for 6. */
  Eigen::VectorXd vector(int count) const;
  /** Names of the five features in log and JSON order. */
  static const std::array<const char*, 5>& names();
  /** Names of the first \p count (5 or 6) features: names(), then "skew". */
  static std::vector<const char*> names(int count);
};

/** Wraps an orientation difference into (−π/2, π/2]: α is defined modulo π. */
double wrapAlpha(double dalpha);

/** s − s* with the α component wrapped modulo π. */
Eigen::Matrix<double, 5, 1> featureError(const Features& s, const Features& s_star);
/** The same on the first \p count (5 or 6) features. */
Eigen::VectorXd featureError(const Features& s, const Features& s_star, int count);

}  // namespace usvs
