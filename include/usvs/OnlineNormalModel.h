#pragma once
/** \file OnlineNormalModel.h
 *  Surface normals estimated online from the contours of successive B-scans and the probe
 *  poses, without a model of the object (the paper's future work; Mebarki, Krupa, Chaumette,
 *  IEEE T-RO 2010). Feeds the out-of-plane part of L (../shared/method.md, "Interaction
 *  matrix"): Kx = nx nz / (nx² + ny²), Ky = ny nz / (nx² + ny²), n in the probe frame.
 *
 *  Contour sample n (n = 0..N−1) lies on the ray of angle θ_n = 2πn/N about the contour's
 *  centre, so n is a 'contour direction'. For each direction of the current frame, with the
 *  current contour point P_n (world frame, [m]):
 *
 *  (1) local frame at P_n: e_t the in-plane unit tangent (P_{n+1} − P_{n−1} normalised), e_m
 *      the in-plane unit normal pointing out of the contour (e_t turned by −90° for a contour
 *      of positive signed area), e_z the probe's z axis (normal to the image plane);
 *  (2) samples: the current frame's points n−k..n+k and, in each key frame, the point j*
 *      nearest to P_n and its neighbours j*−k..j*+k; each sample Q as
 *      (u, w, z) = (e_tᵀ(Q − P_n), e_mᵀ(Q − P_n), e_zᵀ(Q − P_n)) [m], with the spatial
 *      weight κ = (1 − ‖Q − P_n‖²/r²)² (biweight kernel, zero beyond the neighbourhood
 *      radius r): the quadric (3) only has to hold near P_n, and a wider neighbourhood
 *      trades the estimate's noise for the bias of the surface's third-order terms;
 *  (3) the surface near P_n as a height field along e_m, a local quadric:
 *        w = h(u, z) = a0 + a1 u + a2 u² + σ z + b u z + c z²;
 *  (4) exponentially forgotten, robust least squares:
 *        min Σ_i κ_i λ^(age_i) ρ_δ(w_i − h(u_i, z_i)),
 *      age_i = 0 for the current frame, 1, 2, ... for the key frames from the newest, ρ_δ
 *      Huber's loss of threshold δ (robust threshold), solved by iteratively reweighted least
 *      squares. This is the cost that recursive least squares with forgetting factor λ
 *      minimises; it is solved afresh each frame because its regressors live in the moving
 *      local frame (1) and the robust weights need the current residuals;
 *  (5) the normal, outward, world frame: n ∝ ∇(w − h) at (u, z) = (0, 0),
 *        n = (e_m − a1 e_t − σ e_z) / ‖e_m − a1 e_t − σ e_z‖;
 *  (6) excitation, the spread of the samples along e_z that the fit can use for σ [m]:
 *        E = sqrt(Σ_i ω_i / [M⁻¹]_σσ),  M = Σ_i ω_i φ_i φ_iᵀ,  φ = (1, u, u², z, u z, z²),
 *      ω_i the final weights of (4). For samples with the regressor z alone, E is their RMS
 *      elevation; collinearity of z with the other regressors lowers it;
 *  (7) fallback: when E < E_min (min excitation), or the fit is not finite, n = e_m: the
 *      normal in the image plane, perpendicular to the contour (nz = 0, the object taken as
 *      a cylinder along the elevation axis, Kx = Ky = 0). Before the probe has moved out of
 *      its plane this is all a contour can tell;
 *  (8) key frames, a minimum-motion gate: a frame becomes a key frame when the RMS elevation
 *      of its contour points above the plane of the last key frame reaches δ_kf (key frame
 *      motion). Only key frames age the history, so a still probe (or in-plane motion alone)
 *      neither forgets what was learned nor piles up copies of one plane;
 *  (9) slope smoothing: the slopes σ_n of the converged directions are averaged over the
 *      contour index with a Gaussian of standard deviation s samples (slope smoothing),
 *        σ̄_n = Σ_d g_d σ_{n+d} / Σ_d g_d,  g_d = exp(−d²/2s²), |d| ≤ min(3s, (N−1)/2),
 *      over converged directions only, and n = (e_m − a1 e_t − σ̄_n e_z)/‖·‖. The
 *      segmentation's errors along a contour are correlated over frames (the speckle is
 *      frozen in the tissue), so each direction's σ carries an error that the key frames do
 *      not average out, up to ±0.5 in tan of the out-of-plane angle on the lobed heart; L
 *      integrates K along the contour against low-order moments, so what it needs are σ's
 *      low harmonics, and errors in them decide its weakest singular value. s = 8 of 64
 *      samples keeps harmonics 1, 2, 3 of σ(θ) at 73, 29, 6 %.
 *
 *  The estimate of direction n is the normal at the current point P_n; n's sign is irrelevant
 *  to L (L is even in n) and kept outward (5). The zero vector is returned where no normal is
 *  defined (coincident neighbouring points, index out of range): L treats it as grazing. */
#include <cstddef>
#include <deque>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

#include "usvs/Config.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {

/** Throws std::invalid_argument naming the first field of \p config out of range. */
void validate(const OnlineModelConfig& config);

/** The online estimate of the surface normals at the contour points (file comment). */
class OnlineNormalModel : public SurfaceNormalModel {
 public:
  /** \throws std::invalid_argument when \p config is out of range (validate()). */
  explicit OnlineNormalModel(const OnlineModelConfig& config = OnlineModelConfig());

  /** Takes the frame's contour and pose and re-estimates every direction's normal; call it
   *  once per frame, before L is computed from this same contour.
   *  \param contour_xy the N contour samples (x, y) [m] in the probe plane, sample n on the
   *         ray θ_n = 2πn/N; N ≥ 2k + 1. A change of N forgets the history.
   *  \param wMp probe pose in the world frame at this frame
   *  \throws std::invalid_argument when N < 2k + 1 or a coordinate is not finite. */
  void update(const std::vector<Eigen::Vector2d>& contour_xy, const vpHomogeneousMatrix& wMp) override;

  /** Forgets the history (e.g. when the tracker restarts cold): every direction falls back. */
  void reset() override;

  /** \copydoc SurfaceNormalModel::normal
   *  The estimate (5) or the fallback (7) for direction \p index of the last update(), whose
   *  point \p wP is (it is not used). Zero before the first update, for an index ≥ N, and
   *  where the tangent is undefined. */
  Eigen::Vector3d normal(const Eigen::Vector3d& wP, std::size_t index) const override;

  /** Whether direction \p index has its estimate (5) rather than the fallback (7) or no normal. */
  bool converged(std::size_t index) const;
  /** Number of directions not converged(): on the fallback (7) or with no normal. */
  std::size_t fallbackCount() const override;
  /** E of (6) for direction \p index at the last update [m] (0 where undefined). */
  double excitation(std::size_t index) const;
  /** Number N of directions of the last update (0 before the first). */
  std::size_t directions() const { return estimates_.size(); }
  /** Key frames currently in the history (8). */
  std::size_t keyframes() const { return keyframes_.size(); }
  const OnlineModelConfig& config() const { return config_; }

 private:
  /** One contour lifted to the world frame, with the plane it was taken in. */
  struct Frame {
    Eigen::Vector3d wZp = Eigen::Vector3d::UnitZ();  ///< probe z axis (image plane normal), world frame
    Eigen::Vector3d wtp = Eigen::Vector3d::Zero();   ///< probe origin [m], world frame
    std::vector<Eigen::Vector3d> wP;                 ///< the N contour points [m], world frame
  };
  /** The estimate of one direction. */
  struct Estimate {
    Eigen::Vector3d wN = Eigen::Vector3d::Zero();        ///< unit normal, world frame (zero: none)
    Eigen::Vector3d in_plane = Eigen::Vector3d::Zero();  ///< e_m − a1 e_t of (5), world frame
    Eigen::Vector3d e_z = Eigen::Vector3d::Zero();       ///< the probe's z axis, world frame
    double sigma = 0.0;                                  ///< σ of (3): the slope along e_z
    double excitation_m = 0.0;
    bool converged = false;
    /** Sets σ and the normal (5) it gives, wN = (in_plane − σ e_z)/‖·‖. */
    void setSlope(double slope) {
      sigma = slope;
      wN = (in_plane - sigma * e_z).normalized();
    }
  };

  /** Whether \p frame moved out of the last key frame's plane by δ_kf or more (8). */
  bool isKeyframe(const Frame& frame) const;
  /** (2)–(7) for direction \p n of \p current, whose contour has orientation \p orientation
   *  (+1 for a positive signed area, −1 otherwise). */
  Estimate estimate(const Frame& current, std::size_t n, double orientation, bool current_is_keyframe) const;
  /** (9): σ of the converged directions smoothed over the contour index. */
  void smoothSlopes();

  OnlineModelConfig config_;
  std::deque<Frame> keyframes_;      ///< newest first
  std::vector<Estimate> estimates_;  ///< one per direction, from the last update
};

/** Mean angle [rad] between the normals of \p estimate and \p reference at the points of
 *  \p contour_xy (probe plane [m], lifted to the world by wMp), sign-insensitive
 *  (acos |n̂ᵀn|, in [0, π/2]); points where either model has no normal count as π/2.
 *  For tests and logs against a known object. */
double meanAngleError(const SurfaceNormalModel& estimate, const SurfaceNormalModel& reference,
                      const std::vector<Eigen::Vector2d>& contour_xy, const vpHomogeneousMatrix& wMp);

}  // namespace usvs
