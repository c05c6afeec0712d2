#pragma once
/** \file FeatureMoments.h
 *  The five moment features s = (xg, yg, α, a, l1), or the six with the skew invariant ς
 *  (servo.features six), as a ViSP visual feature, so that
 *  vpServo (EYEINHAND_CAMERA, interaction matrix CURRENT) computes v = −λ L⁺ (s − s*)
 *  (../shared/method.md, "Control law"). */
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/visual_features/vpBasicFeature.h>

#include "usvs/InteractionMatrix.h"
#include "usvs/Moments.h"

namespace usvs {

/** Weights w of the rows of s − s* and L, (W e, W L) with W = diag(w); one per feature. */
using RowWeights = Eigen::VectorXd;

/** W = diag(1, 1, l1*, 1/(2√a*), 1[, l1*]), which puts every row in metres: α as the arc l1*·δα
 *  that the end of the major semi-axis sweeps, a as δ√a = δa / (2√a*), the dimensionless ς as
 *  l1*·δς, a length on the section's scale. In SI the area row
 *  is 1e-2 to 1e-3 of the others (m² against m), so that cond(L) mixes units with geometry;
 *  vpServo's pseudo-inverse zeroes the singular values below 1e-6·σ_max, and once an
 *  ill-defined α (a nearly isotropic section) inflates σ_max it zeroes the area's
 *  direction: v = 0 while a ≠ a* (docs/servo.md). The control law itself is unchanged: for a
 *  full-row-rank L (5 × 6), (W L)⁺ W e = Lᵀ W (W L Lᵀ W)⁻¹ W e = Lᵀ (L Lᵀ)⁻¹ e = L⁺ e, and for
 *  an invertible 6 × 6 L, (W L)⁻¹ W e = L⁻¹ e.
 *  \param s_star the desired features (a* > 0, l1* > 0)
 *  \param count 5 or 6 features. */
RowWeights commensurateWeights(const Features& s_star, int count = Features::size);

/** A vpBasicFeature of dimension 5 (or 6) that holds s and its interaction matrix L (5×6 or
 *  6×6, from interactionMatrix(), featureRows()): it does not compute L itself, since L needs
 *  the contour and the surface model. Rows of L and components of s: xg [m], yg [m], α [rad],
 *  a [m²], l1 [m][, ς [1]].
 *  interaction() and error() return W L and W (s − s*) (weights 1 unless setWeights()). */
class FeatureMoments : public vpBasicFeature {
 public:
  /** \param count the number of features, 5 (xg, yg, α, a, l1) or 6 (and ς). */
  explicit FeatureMoments(int count = Features::size);

  /** s = 0, L = 0, not built. */
  void init() override;
  /** Sets the current features and their interaction matrix (count × 6). */
  void build(const Features& s, const Eigen::MatrixXd& L);
  Features features() const;
  /** The row weights W of interaction() and error(); give s and s* the same ones. */
  void setWeights(const RowWeights& w) { w_ = w; }

  /** W L, the stored L with its rows weighted, restricted to the rows of \p select (selectXg() | ...).
   *  \throws vpFeatureException notInitializedError before build(). */
  vpMatrix interaction(unsigned int select = FEATURE_ALL) override;
  /** W (s − s*) on the rows of \p select, the α component wrapped modulo π into (−π/2, π/2]
   *  before weighting.
   *  \throws vpFeatureException sizeMismatchError when s* is not of this feature's dimension. */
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
  static unsigned int selectSkew() { return FEATURE_LINE[5]; }

 private:
  static constexpr unsigned int kAlpha = 2;
  int count_;
  vpMatrix L_;
  RowWeights w_;
};

/** The ViSP matrix of an Eigen one, same size. */
vpMatrix toVisp(const Eigen::MatrixXd& M);

}  // namespace usvs
