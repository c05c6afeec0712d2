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

/** A vpBasicFeature of dimension 5 that holds s and its interaction matrix L (5×6, from
 *  interactionMatrix()): it does not compute L itself, since L needs the contour and the
 *  surface model. Rows of L and components of s: xg [m], yg [m], α [rad], a [m²], l1 [m]. */
class FeatureMoments : public vpBasicFeature {
 public:
  FeatureMoments();

  /** s = 0, L = 0, not built. */
  void init() override;
  /** Sets the current features and their interaction matrix. */
  void build(const Features& s, const FeaturesInteraction& L);
  Features features() const;

  /** The stored L, restricted to the rows of \p select (selectXg() | ...).
   *  \throws vpFeatureException notInitializedError before build(). */
  vpMatrix interaction(unsigned int select = FEATURE_ALL) override;
  /** s − s* on the rows of \p select, the α component wrapped modulo π into (−π/2, π/2].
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
};

/** The ViSP matrix of an Eigen one, same size. */
vpMatrix toVisp(const Eigen::MatrixXd& M);

}  // namespace usvs
