#include "usvs/FeatureMoments.h"

#include <cmath>
#include <iostream>
#include <string>

#include <visp3/visual_features/vpFeatureException.h>

namespace usvs {

RowWeights commensurateWeights(const Features& s_star, int count) {
  RowWeights w = RowWeights::Ones(count);
  w(2) = s_star.l1;
  w(3) = 1.0 / (2.0 * std::sqrt(s_star.a));
  if (count > Features::size) w(5) = s_star.l1;
  return w;
}

FeatureMoments::FeatureMoments(int count) : count_(count), w_(RowWeights::Ones(count)) { init(); }

void FeatureMoments::init() {
  dim_s = static_cast<unsigned int>(count_);
  nbParameters = 1;  // the one parameter: whether build() gave s and L
  s.resize(dim_s);
  L_.resize(dim_s, 6);
  delete[] flags;
  flags = new bool[nbParameters];
  resetFlags();
}

void FeatureMoments::build(const Features& current, const Eigen::MatrixXd& L) {
  const Eigen::VectorXd v = current.vector(count_);
  for (unsigned int i = 0; i < dim_s; ++i) s[i] = v(i);
  L_ = toVisp(L);
  flags[0] = true;
}

Features FeatureMoments::features() const {
  Features f{s[0], s[1], s[2], s[3], s[4]};
  if (dim_s > Features::size) f.skew = s[5];
  return f;
}

vpMatrix FeatureMoments::interaction(unsigned int select) {
  if (!flags[0])
    throw vpFeatureException(vpFeatureException::notInitializedError,
                             "FeatureMoments::interaction: build() was not called");
  vpMatrix L;
  for (unsigned int i = 0; i < dim_s; ++i)
    if (FEATURE_LINE[i] & select) L.stack(w_(i) * L_.getRow(i));
  return L;
}

vpColVector FeatureMoments::error(const vpBasicFeature& s_star, unsigned int select) {
  if (s_star.getDimension() != dim_s)
    throw vpFeatureException(vpFeatureException::sizeMismatchError,
                             "FeatureMoments::error: s* must have dimension " + std::to_string(dim_s));
  vpColVector e;
  for (unsigned int i = 0; i < dim_s; ++i) {
    if (!(FEATURE_LINE[i] & select)) continue;
    const double d = s[i] - s_star[i];
    e.stack(w_(i) * (i == kAlpha ? wrapAlpha(d) : d));
  }
  return e;
}

void FeatureMoments::print(unsigned int select) const {
  std::cout << "FeatureMoments:";
  for (unsigned int i = 0; i < dim_s; ++i)
    if (FEATURE_LINE[i] & select) std::cout << ' ' << Features::names(count_)[i] << '=' << s[i];
  std::cout << '\n';
}

vpBasicFeature* FeatureMoments::duplicate() const { return new FeatureMoments(*this); }

void FeatureMoments::display(const vpCameraParameters&, const vpImage<unsigned char>&, const vpColor&,
                             unsigned int) const {}

void FeatureMoments::display(const vpCameraParameters&, const vpImage<vpRGBa>&, const vpColor&, unsigned int) const {}

vpMatrix toVisp(const Eigen::MatrixXd& M) {
  vpMatrix V(static_cast<unsigned int>(M.rows()), static_cast<unsigned int>(M.cols()));
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) V[i][j] = M(i, j);
  return V;
}

}  // namespace usvs
