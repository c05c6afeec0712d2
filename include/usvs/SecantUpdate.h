#pragma once
/** \file SecantUpdate.h
 *  A secant (Broyden) correction of the five features' interaction matrix along the plane
 *  search's sweep (servo.plane_search.secant_gain, docs/sixth_feature.md).
 *
 *  The sweep moves along n, the null vector of L̂, the interaction matrix of the five features
 *  (xg, yg, α, a, l1) from the model's normals (PlaneSearch.h, S1). Where the model is not the
 *  object (an ellipsoid fitted to a lobed heart), L̂ n ≠ 0 for the section's true L, the features
 *  lag behind the sweep, and the probe sweeps poses off the curve of equal five features. The
 *  features' measured change over the last K frames is the true L applied to the motion, to
 *  first order, so L̂ + ΔL is corrected towards it along that motion (Broyden's update, in the
 *  norm of D = diag(1, 1, 1, ℓ, ℓ, ℓ)):
 *
 *      ξ = log(p_(k−K)M p_k)   (vpExponentialMap, dt = 1) [m, rad]
 *      Δe = e_k − e_(k−K)      (e = s − s*, α's difference wrapped modulo π)
 *      ΔL ← ΔL + β (Δe − (L̂_k + ΔL) ξ) (D² ξ)ᵀ / (ξᵀ D² ξ)                                   (B1)
 *
 *  With β = 1 one update makes (L̂_k + ΔL) ξ = Δe; β < 1 filters the segmentation's noise
 *  over successive windows. The law and the sweep's n then use L̂ + ΔL. */
#include <deque>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

namespace usvs {

/** ΔL of (B1), 5 × 6, from the frames given to observe(). */
class SecantUpdate {
 public:
  /** \param gain β of (B1) [1], in 0..1 (0: no correction) \param frames K of (B1), ≥ 1
   *  \param ell ℓ of D [m] */
  SecantUpdate(double gain, int frames, double ell);

  /** One frame: the probe's pose \p wMp, the five feature errors \p e (s − s*, α wrapped) and the
   *  model's 5 × 6 \p L there; updates ΔL by (B1) once K frames are behind it. */
  void observe(const vpHomogeneousMatrix& wMp, const Eigen::VectorXd& e, const Eigen::MatrixXd& L);
  /** Forgets the frames and ΔL. */
  void reset();
  /** Forgets the frames, keeps ΔL: the next window starts at the next frame. */
  void pause() { window_.clear(); }
  /** ΔL [the rows' units per m, per rad], zero until K + 1 frames were observed. */
  const Eigen::MatrixXd& correction() const { return dL_; }

 private:
  struct Sample {
    vpHomogeneousMatrix wMp;
    Eigen::VectorXd e;
  };
  double gain_;
  std::size_t frames_;
  Eigen::Matrix<double, 6, 1> D2_;  ///< the diagonal of D²
  Eigen::MatrixXd dL_;
  std::deque<Sample> window_;
};

}  // namespace usvs
