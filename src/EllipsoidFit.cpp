#include "usvs/EllipsoidFit.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/LevenbergMarquardt>

#include "usvs/Pose.h"

namespace usvs {

namespace {

/** The upper triangle of a symmetric 3 × 3, (00, 11, 22, 01, 02, 12), and back. The off-diagonal
 *  entries weigh √2 each, so that the 6-vector's norm is the matrix's Frobenius norm. */
constexpr int kRow[6] = {0, 1, 2, 0, 0, 1}, kCol[6] = {0, 1, 2, 1, 2, 2};

Eigen::Matrix3d symmetric(const Eigen::Matrix<double, 6, 1>& v) {
  Eigen::Matrix3d S;
  for (int k = 0; k < 6; ++k) S(kRow[k], kCol[k]) = S(kCol[k], kRow[k]) = k < 3 ? v(k) : v(k) / std::sqrt(2.0);
  return S;
}

Eigen::Matrix<double, 6, 1> triangle(const Eigen::Matrix3d& S) {
  Eigen::Matrix<double, 6, 1> v;
  for (int k = 0; k < 6; ++k) v(k) = k < 3 ? S(k, k) : std::sqrt(2.0) * S(kRow[k], kCol[k]);
  return v;
}

/** f(A) of a symmetric A through its eigenvalues. */
template <class F>
Eigen::Matrix3d function(const Eigen::Matrix3d& A, F f) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  return eig.eigenvectors() * eig.eigenvalues().unaryExpr(f).asDiagonal() * eig.eigenvectors().transpose();
}

/** (R1) for Eigen's Levenberg–Marquardt (its dense functor), with the Jacobian by central
 *  differences of a fixed step in the scaled unknowns (Eigen's NumericalDiff scales its step
 *  with √|x_j|, which vanishes where an unknown is nearly but not exactly zero). */
template <class Residuals>
struct Objective : Eigen::DenseFunctor<double> {
  static constexpr double kStep = 1e-6;  ///< of the unknowns, each scaled by its prior deviation

  Objective(const Residuals& residuals, int count) : Eigen::DenseFunctor<double>(9, count), residuals(residuals) {}
  int operator()(const InputType& x, ValueType& r) const {
    residuals(x, r);
    return 0;
  }
  int df(const InputType& x, JacobianType& J) const {
    InputType xh = x;
    ValueType ahead(values()), behind(values());
    for (int j = 0; j < inputs(); ++j) {
      xh(j) = x(j) + kStep;
      residuals(xh, ahead);
      xh(j) = x(j) - kStep;
      residuals(xh, behind);
      xh(j) = x(j);
      J.col(j) = (ahead - behind) / (2 * kStep);
    }
    return 0;
  }

  const Residuals& residuals;
};

}  // namespace

EllipsoidParameters EllipsoidParameters::of(const ModelConfig& config) {
  return {config.center_m, config.semi_axes_m, rotationOf(config.rotation_rad)};
}

EllipsoidParameters EllipsoidParameters::of(const Eigen::Vector3d& center_m, const Eigen::Matrix3d& Q,
                                            const EllipsoidParameters& like) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Q);
  EllipsoidParameters e;
  e.center_m = center_m;
  bool taken[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {  // the eigenvector nearest each of like's axes, in its sense
    int best = -1;
    for (int j = 0; j < 3; ++j)
      if (!taken[j] && (best < 0 || std::abs(eig.eigenvectors().col(j).dot(like.wRo.col(i))) >
                                        std::abs(eig.eigenvectors().col(best).dot(like.wRo.col(i)))))
        best = j;
    taken[best] = true;
    const Eigen::Vector3d axis = eig.eigenvectors().col(best);
    e.wRo.col(i) = axis.dot(like.wRo.col(i)) < 0 ? Eigen::Vector3d(-axis) : axis;
    e.semi_axes_m(i) = 1.0 / std::sqrt(eig.eigenvalues()(best));
  }
  if (e.wRo.determinant() < 0) e.wRo.col(2) = -e.wRo.col(2);
  return e;
}

EllipsoidFit::EllipsoidFit(const EllipsoidParameters& prior, const RefinedModelConfig& config)
    : prior_(prior), config_(config) {
  if (!(config.point_sd_m > 0 && config.centre_sd_m > 0 && config.axes_sd > 0))
    throw std::invalid_argument("EllipsoidFit: every deviation must be > 0");
  const Eigen::Matrix3d Q0 = prior.ellipsoid().Q();
  root_ = function(Q0, [](double l) { return std::sqrt(l); });
  inverse_root_ = function(Q0, [](double l) { return 1.0 / std::sqrt(l); });
}

double EllipsoidFit::distance(const Eigen::Vector3d& center_m, const Eigen::Matrix3d& Q, const Eigen::Vector3d& P) {
  const Eigen::Vector3d d = P - center_m;
  const double u = std::sqrt(d.dot(Q * d));
  return u > 0 ? d.norm() * (1.0 - 1.0 / u) : 0.0;
}

Eigen::Vector3d EllipsoidFit::center(const Unknowns& x) const {
  return prior_.center_m + config_.centre_sd_m * x.head<3>();
}

Eigen::Matrix3d EllipsoidFit::Q(const Unknowns& x) const {
  const double sd = 2 * std::log1p(config_.axes_sd);
  const Eigen::Matrix3d S = symmetric(sd * x.tail<6>());
  return root_ * function(S, [](double l) { return std::exp(l); }) * root_;
}

EllipsoidFit::Unknowns EllipsoidFit::unknowns(const EllipsoidParameters& e) const {
  Unknowns x;
  x.head<3>() = (e.center_m - prior_.center_m) / config_.centre_sd_m;
  const Eigen::Matrix3d S =
      function(inverse_root_ * e.ellipsoid().Q() * inverse_root_, [](double l) { return std::log(l); });
  x.tail<6>() = triangle(S) / (2 * std::log1p(config_.axes_sd));
  return x;
}

void EllipsoidFit::residuals(const std::vector<Eigen::Vector3d>& points, const Unknowns& x, Eigen::VectorXd& r) const {
  const Eigen::Vector3d c = center(x);
  const Eigen::Matrix3d Qx = Q(x);
  for (std::size_t i = 0; i < points.size(); ++i) r(Eigen::Index(i)) = distance(c, Qx, points[i]) / config_.point_sd_m;
  r.tail<9>() = x;  // the prior's terms: the unknowns are scaled by their deviations
}

EllipsoidParameters EllipsoidFit::fit(const std::vector<Eigen::Vector3d>& points,
                                      const EllipsoidParameters& start) const {
  // The solver's unknowns are the step from the start, which is then exactly 0: its first step
  // bound is proportional to the unknowns' norm, and a start that is zero but for rounding
  // would stop it at once.
  const Unknowns x0 = unknowns(start);
  auto evaluate = [&](const Eigen::VectorXd& step, Eigen::VectorXd& r) { residuals(points, x0 + step, r); };
  Objective<decltype(evaluate)> objective(evaluate, int(points.size()) + 9);
  Eigen::LevenbergMarquardt<Objective<decltype(evaluate)>> lm(objective);
  lm.setMaxfev(200);
  Eigen::VectorXd step = Eigen::VectorXd::Zero(9);
  lm.minimize(step);
  const Unknowns x = x0 + step;
  if (!x.allFinite()) return start;
  return EllipsoidParameters::of(center(x), Q(x), prior_);
}

}  // namespace usvs
