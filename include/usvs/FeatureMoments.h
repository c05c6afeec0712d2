#pragma once
/** \file FeatureMoments.h
 *  The five moment features s = (xg, yg, α, a, l1) as a ViSP visual feature, so that
 *  vpServo (EYEINHAND_CAMERA, interaction matrix CURRENT) computes v = −λ L⁺ (s − s*)
 *  (../shared/method.md, "Control law"). */
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/visual_features/vpBasicFeature.h>

#include "usvs/InteractionMatrix.h"
#include "usvs/Moments.h"

namespace usvs {

/** Weights w of the rows of s − s* and L, (W e, W L) with W = diag(w). */
using RowWeights = Eigen::Matrix<double, 5, 1>;

/** W = diag(1, 1, l1*, 1/(2√a*), 1), which puts every row in metres: α as the arc l1*·δα
 *  that the end of the major semi-axis sweeps, a as δ√a = δa / (2√a*). In SI the area row
 *  is 1e-2 to 1e-3 of the others (m² against m), so that cond(L) mixes units with geometry;
 *  vpServo's pseudo-inverse zeroes the singular values below 1e-6·σ_max, and once an
 *  ill-defined α (a nearly isotropic section) inflates σ_max it zeroes the area's
 *  direction: v = 0 while a ≠ a* (docs/servo.md). The control law itself is unchanged: for a
 *  full-row-rank L (5 × 6), (W L)⁺ W e = Lᵀ W (W L Lᵀ W)⁻¹ W e = Lᵀ (L Lᵀ)⁻¹ e = L⁺ e.
 *  \param s_star the desired features (a* > 0, l1* > 0). */
RowWeights commensurateWeights(const Features& s_star);

/** A vpBasicFeature of dimension 5 that holds s and its interaction matrix L (5×6, from
 *  interactionMatrix()): it does not compute L itself, since L needs the contour and the
 *  surface model. Rows of L and components of s: xg [m], yg [m], α [rad], a [m²], l1 [m].
 *  interaction() and error() return W L and W (s − s*) (weights 1 unless setWeights()). */
class FeatureMoments : public vpBasicFeature {
 public:
  FeatureMoments();

  /** s = 0, L = 0, not built. */
  void init() override;
  /** Sets the current features and their interaction matrix. */
  void build(const Features& s, const FeaturesInteraction& L);
  Features features() const;
  /** The row weights W of interaction() and error(); give s and s* the same ones. */
  void setWeights(const RowWeights& w) { w_ = w; }

  /** W L, the stored L with its rows weighted, restricted to the rows of \p select (selectXg() | ...).
   *  \throws vpFeatureException notInitializedError before build(). */
  vpMatrix interaction(unsigned int select = FEATURE_ALL) override;
  /** W (s − s*) on the rows of \p select, the α component wrapped modulo π into (−π/2, π/2]
   *  before weighting.
   *  \throws vpFeatureException sizeMismatchError when s* is not of dimension 5. */
  vpColVector error(const vpBasicFeature& s_star, unsigned int select = FEATURE_ALL) override;
  void print(unsigned int select = FEATURE_ALL) const override;
  /** A copy of this feature (s, L), owned by the caller. */
  vpBasicFeature* duplicate() const override;

  /** No drawing: the features live in the probe plane of a B-scan, not in a camera image
   *  (contours are drawn by the figures, in pixels of the B-scan). */
  void display(const vpCameraParameters& cam, const vpImage<unsigned char>& I, const vpColor& color = vpColor::green,
               unsigned int thickness = 1) const override;
  /** No drawing, as the other overload. */
  void display(const vpCameraParameters& cam, const vpImage<vpRGBa>& I, const vpColor& color = vpColor::green,
               unsigned int thickness = 1) const override;

  /** Selectors of one feature, to combine with | in vpServo::addFeature(). */
  static unsigned int selectXg() { return FEATURE_LINE[0]; }
  static unsigned int selectYg() { return FEATURE_LINE[1]; }
  static unsigned int selectAlpha() { return FEATURE_LINE[2]; }
  static unsigned int selectArea() { return FEATURE_LINE[3]; }
  static unsigned int selectL1() { return FEATURE_LINE[4]; }

 private:
  static constexpr unsigned int kAlpha = 2;
  vpMatrix L_;
  RowWeights w_ = RowWeights::Ones();
};

/** The ViSP matrix of an Eigen one, same size. */
vpMatrix toVisp(const Eigen::MatrixXd& M);

}  // namespace usvs
