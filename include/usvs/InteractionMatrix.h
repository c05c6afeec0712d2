#pragma once
/** \file InteractionMatrix.h
 *  The interaction matrix L of the features s = (xg, yg, α, a, l1), ṡ = L v
 *  (../shared/method.md, "Interaction matrix"; Mebarki, Krupa, Collewet, MICCAI 2008,
 *  eq. (3) for the in-plane block). v = (vx, vy, vz, ωx, ωy, ωz) is the probe's velocity
 *  screw in the probe frame [m/s, rad/s], ViSP's column order; the rows are
 *  (xg, yg, α, a, l1). Everything is SI: L's rows are in [1], [1], [1/m], [m], [1] per
 *  m/s in the translation columns and [m], [m], [1], [m²], [m] per rad/s in the rotation
 *  columns. */
#include <cstddef>
#include <utility>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

#include "usvs/Moments.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {

/** A 5×6 interaction matrix of s = (xg, yg, α, a, l1): rows xg, yg, alpha, area, l1;
 *  columns vx, vy, vz, ωx, ωy, ωz. */
using FeaturesInteraction = Eigen::Matrix<double, 5, 6>;

/** The 10×6 interaction matrix of the raw moments m00, m10, m01, m20, m11, m02, m30, m21,
 *  m12, m03 (rows, in that order; row k is the moment of order momentOrder(k)); same columns. */
using MomentsInteraction = Eigen::Matrix<double, 10, 6>;

/** One row of an interaction matrix, columns (vx, vy, vz, ωx, ωy, ωz). */
using InteractionRow = Eigen::Matrix<double, 1, 6>;

/** (i, j) of row k of a MomentsInteraction: (0,0), (1,0), (0,1), (2,0), (1,1), (0,2), (3,0),
 *  (2,1), (1,2), (0,3). */
std::pair<int, int> momentOrder(int k);

/** Default grazing threshold: a contour point grazes when sqrt(nx² + ny²) < 1e-2, i.e.
 *  when its model normal is within 0.57° of the probe's z axis (image plane tangent to
 *  the surface). There |K| would exceed 1/threshold = 100. */
constexpr double kDefaultGrazingThreshold = 1e-2;

/** Slopes of the surface at the contour points (method.md):
 *  K = (Kx, Ky) = (nx·nz, ny·nz) / max(nx² + ny², τ²), n the model normal rotated into
 *  the probe frame, τ the grazing threshold. Dimensionless, one per contour point. */
struct SurfaceSlopes {
  std::vector<Eigen::Vector2d> K;
  std::size_t grazing_points = 0;  ///< points where nx² + ny² < τ² (K regularised there)
};

/** The slopes K at each contour point (x, y) [m] of the probe plane, the point lifted to
 *  the world by wMp and its normal asked from \p model with the point's index.
 *  \param tau grazing threshold τ > 0 on sqrt(nx² + ny²), dimensionless. */
SurfaceSlopes surfaceSlopes(const std::vector<Eigen::Vector2d>& contour, const vpHomogeneousMatrix& wMp,
                            const SurfaceNormalModel& model, double tau = kDefaultGrazingThreshold);

/** The in-plane columns (vx, vy, ωz) of the moments' interaction, exact from the moments:
 *  m_vx = −i m_{i−1,j},  m_vy = −j m_{i,j−1},  m_ωz = i m_{i−1,j+1} − j m_{i+1,j−1}.
 *  The other columns are zero. */
MomentsInteraction inPlaneMomentsInteraction(const Moments& m);

/** Tangent elements d_k ≈ x'(t_k) Δt of a closed contour, oriented to a positive signed
 *  area, one per point [m]: the trapezoidal rule's ½(p_{k+1} − p_{k−1}) (the paper's L;
 *  accurate to ~(2πk/N)²/6 on harmonic k of the curve). */
std::vector<Eigen::Vector2d> centralTangents(const std::vector<Eigen::Vector2d>& contour);

/** The same from the derivative of the contour's trigonometric interpolant (DFT): exact for
 *  a curve that is a trigonometric polynomial of degree < N/2 in a parameter the points
 *  sample regularly, as the snake's x(θ_n) (degree h + 1), spectrally accurate on any smooth
 *  curve so sampled; not for polygons with corners. */
std::vector<Eigen::Vector2d> spectralTangents(const std::vector<Eigen::Vector2d>& contour);

/** The out-of-plane columns (vz, ωx, ωy) of the moments' interaction as contour integrals,
 *  f = x^i y^j, along the contour oriented to a positive signed area:
 *  m_vz = −∮ f (Kx dy − Ky dx),  m_ωx = −∮ f y (Kx dy − Ky dx),  m_ωy = ∮ f x (Kx dy − Ky dx),
 *  by the trapezoidal rule on the closed contour with the tangent elements \p d
 *  (centralTangents() or spectralTangents()). \p slopes has one K per contour point. The
 *  other columns are zero. */
MomentsInteraction outOfPlaneMomentsInteraction(const std::vector<Eigen::Vector2d>& contour,
                                                const SurfaceSlopes& slopes, const std::vector<Eigen::Vector2d>& d);

/** The centred moments' rows (μ20, μ11, μ02) from the raw moments' rows (chain rule):
 *  L_μ20 = L_m20 − 2 xg L_m10 + xg² L_m00,  L_μ02 = L_m02 − 2 yg L_m01 + yg² L_m00,
 *  L_μ11 = L_m11 − yg L_m10 − xg L_m01 + xg yg L_m00. */
Eigen::Matrix<double, 3, 6> centredMomentsInteraction(const Moments& m, const MomentsInteraction& Lm);

/** The row of any centred moment μ_pq, p + q ≤ 3, from the raw moments' rows (chain rule of
 *  μ_pq = Σ C(p,k) C(q,l) (−xg)^(p−k) (−yg)^(q−l) m_kl, ∂μ_pq/∂xg = −p μ_(p−1,q)):
 *  L_μpq = Σ C(p,k) C(q,l) (−xg)^(p−k) (−yg)^(q−l) L_mkl − p μ_(p−1,q) L_xg − q μ_(p,q−1) L_yg.
 *  For p + q = 2 the last two terms vanish (μ10 = μ01 = 0): centredMomentsInteraction(). */
InteractionRow L_mu(const Moments& m, const MomentsInteraction& Lm, int p, int q);

/** L_xg = (L_m10 − xg L_m00) / a  (and L_yg likewise with m01, yg). */
Eigen::Matrix<double, 1, 6> L_xg(const Moments& m, const MomentsInteraction& Lm);
Eigen::Matrix<double, 1, 6> L_yg(const Moments& m, const MomentsInteraction& Lm);

/** α = ½ atan2(2 μ11, Δ), Δ = μ20 − μ02:  L_α = (Δ L_μ11 − μ11 L_Δ) / (Δ² + 4 μ11²).
 *  Zero for an isotropic section (Δ = μ11 = 0), where α is undefined.
 *  \param Lmu rows (μ20, μ11, μ02) of centredMomentsInteraction. */
Eigen::Matrix<double, 1, 6> L_alpha(const Moments& m, const Eigen::Matrix<double, 3, 6>& Lmu);

/** l1 = sqrt(u), u = 2 (σ + r) / a, σ = μ20 + μ02, r = sqrt(Δ² + 4 μ11²):
 *  L_l1 = L_u / (2 l1),  L_u = (2 (L_σ + L_r) − u L_a) / a,  L_r = (Δ L_Δ + 4 μ11 L_μ11) / r
 *  (L_r = 0 for an isotropic section, r = 0). */
Eigen::Matrix<double, 1, 6> L_l1(const Moments& m, const MomentsInteraction& Lm,
                                 const Eigen::Matrix<double, 3, 6>& Lmu);

/** The sixth feature ς = r / a^(5/2), r = √(P² + Q²), P = μ30 + μ12, Q = μ21 + μ03
 *  (skewInvariant(), docs/sixth_feature.md):
 *  L_ς = (P L_P + Q L_Q) / (r a^(5/2)) − (5/2) ς L_a / a.
 *  Zero where r = 0 (a centrally symmetric section, e.g. any ellipse), where ς = |c21| / a^(5/2)
 *  has no derivative. Units [1/m] per m/s, [1] per rad/s. */
InteractionRow L_skew(const Moments& m, const MomentsInteraction& Lm);

/** The features' interaction from the moments and their interaction (chain rule). */
FeaturesInteraction featuresInteraction(const Moments& m, const MomentsInteraction& Lm);

/** What the loop may log about one interaction matrix. */
struct InteractionDiagnostics {
  std::size_t contour_points = 0;
  std::size_t grazing_points = 0;  ///< contour points with a regularised K (see SurfaceSlopes)
};

/** An interaction matrix and its diagnostics. */
struct Interaction {
  FeaturesInteraction L = FeaturesInteraction::Zero();
  /** Row of the sixth feature ς (servo.features: six), with spectralTangents(): a small
   *  difference of order-3 moments, it amplifies the central tangents' error (at the snake's
   *  64 samples up to 150 % on the egg, docs/sixth_feature.md). */
  InteractionRow L_skew = InteractionRow::Zero();
  InteractionDiagnostics diagnostics;
};

/** L of the section bounded by \p contour: a closed simple polygon (x, y) [m] in the
 *  probe plane, either orientation, at least 3 points, the last joined to the first.
 *  \param wMp probe pose in the world frame
 *  \param model source of the surface normals (world frame)
 *  \param tau grazing threshold, see surfaceSlopes()
 *  \throws std::invalid_argument when the contour has fewer than 3 points or no area. */
Interaction interactionMatrix(const std::vector<Eigen::Vector2d>& contour, const vpHomogeneousMatrix& wMp,
                              const SurfaceNormalModel& model, double tau = kDefaultGrazingThreshold);

/** The same, with the moments \p m of the section given (e.g. the exact moments of a smooth
 *  curve, PolarContour::momentsProbe()) instead of those of the polygon: the in-plane part
 *  (eq. 3) and the chain rule to the features then use the moments the features s are
 *  computed from, so that L's rows are those of this s (L_xg = (−1, 0, …, yg) with the same
 *  yg); the out-of-plane contour integral still runs over the polygon \p contour.
 *  \param skew_row false: L_skew is left zero (five features), its spectral tangents not
 *  computed
 *  \throws std::invalid_argument when the contour has fewer than 3 points or m has no area. */
Interaction interactionMatrix(const Moments& m, const std::vector<Eigen::Vector2d>& contour,
                              const vpHomogeneousMatrix& wMp, const SurfaceNormalModel& model,
                              double tau = kDefaultGrazingThreshold, bool skew_row = true);

/** The rows of the first \p count (5 or 6) features: L, then L_skew for 6. */
Eigen::MatrixXd featureRows(const Interaction& interaction, int count);

/** cond(L) = σ_max / σ_min of the singular values of L, 5×6 or 6×6 (SI units as in this
 *  file; the value depends on them). +∞ when σ_min = 0. */
double conditionNumber(const Eigen::MatrixXd& L);

/** Default threshold of nearSingular(), on cond(L) in SI units. On the paper's object
 *  (semi-axes 20, 12, 10 mm) sections tilted by a few degrees give 4·10³ to 4·10⁴: the
 *  area row, in m², makes the smallest singular value ~10⁻⁴ of the others. Toward a plane
 *  parallel to a principal plane of an ellipsoid cond grows as 1/tilt and passes 10⁵ within
 *  about 0.2° of it; on it L has rank 4 (a and l1 stationary at the symmetry plane, their
 *  rows collinear off it), cond ≥ 10¹⁵. */
constexpr double kNearSingularCondition = 1e5;

/** Whether L is too badly conditioned to servo on all five features (cond ≥ threshold). */
bool nearSingular(double cond, double threshold = kNearSingularCondition);

}  // namespace usvs
