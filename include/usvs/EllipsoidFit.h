#pragma once
/** \file EllipsoidFit.h
 *  The ellipsoid model refined from the organ's surface as the probe sees it
 *  (docs/sixth_feature.md, "The model refined online"): the maximum a posteriori ellipsoid of
 *  contour points lifted to the world frame, with the pre-operative model as its prior.
 *
 *  The ellipsoid (P − c)ᵀ Q (P − c) = 1 has the unknowns c [m] and a symmetric S [3 × 3,
 *  dimensionless], Q = Q₀^½ exp(S) Q₀^½: S = 0 is the prior's shape and axes, and every S
 *  gives a positive definite Q, with no choice of axis order to trap the fit (a turn of the
 *  axes is part of S). The fit minimises
 *
 *      Σ_i (d_i / σ_P)² + ‖(c − c₀) / σ_c‖² + ‖S‖_F² / σ_S²,   σ_S = 2 ln(1 + axes_sd)     (R1)
 *
 *      d_i = ‖P_i − c‖ (1 − 1 / u_i),   u_i = √((P_i − c)ᵀ Q (P_i − c))                    (R2)
 *
 *  d_i [m] is the signed distance from P_i to the surface along the ray from the centre (exact
 *  on a sphere); σ_S is the deviation of ln(1/a²) for a semi-axis a off by axes_sd. Eigen's
 *  Levenberg–Marquardt, on the unknowns scaled by their deviations, from the last estimate. */
#include <vector>

#include <Eigen/Core>

#include "usvs/Config.h"
#include "usvs/Ellipsoid.h"

namespace usvs {

/** An ellipsoid by its centre, semi-axes and axes (Ellipsoid keeps only c and Q). */
struct EllipsoidParameters {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();     ///< c [m]
  Eigen::Vector3d semi_axes_m = Eigen::Vector3d::Ones();  ///< (a, b, c) [m], all > 0
  Eigen::Matrix3d wRo = Eigen::Matrix3d::Identity();      ///< columns: its x', y', z' in the world frame

  /** Of model.center_mm, semi_axes_mm and rotation_deg. */
  static EllipsoidParameters of(const ModelConfig& config);
  /** Of c and Q, its axes in the order and sense nearest to \p like's (a rotation). */
  static EllipsoidParameters of(const Eigen::Vector3d& center_m, const Eigen::Matrix3d& Q,
                                const EllipsoidParameters& like);
  Ellipsoid ellipsoid() const { return Ellipsoid(center_m, semi_axes_m, wRo); }
};

/** (R1) about a fixed prior. */
class EllipsoidFit {
 public:
  /** \throws std::invalid_argument when a deviation of \p config is not > 0 */
  EllipsoidFit(const EllipsoidParameters& prior, const RefinedModelConfig& config);

  /** The minimum of (R1) over \p points [m, world frame], started from \p start. */
  EllipsoidParameters fit(const std::vector<Eigen::Vector3d>& points, const EllipsoidParameters& start) const;

  /** d of (R2) [m] for the ellipsoid of centre \p center_m and matrix \p Q [1/m²]. */
  static double distance(const Eigen::Vector3d& center_m, const Eigen::Matrix3d& Q, const Eigen::Vector3d& P);

 private:
  using Unknowns = Eigen::Matrix<double, 9, 1>;  ///< (c − c₀)/σ_c, then S's upper triangle /σ_S
  Eigen::Vector3d center(const Unknowns& x) const;
  Eigen::Matrix3d Q(const Unknowns& x) const;
  Unknowns unknowns(const EllipsoidParameters& e) const;
  /** The residuals of (R1), points first: \p r has points.size() + 9 rows. */
  void residuals(const std::vector<Eigen::Vector3d>& points, const Unknowns& x, Eigen::VectorXd& r) const;

  EllipsoidParameters prior_;
  RefinedModelConfig config_;
  Eigen::Matrix3d root_, inverse_root_;  ///< Q₀^½ and Q₀^−½ [1/m, m]
};

}  // namespace usvs
