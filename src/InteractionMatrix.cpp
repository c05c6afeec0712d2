#include "usvs/InteractionMatrix.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/SVD>

#include "usvs/Pose.h"

namespace usvs {

namespace {

constexpr int kVx = 0, kVy = 1, kVz = 2, kWx = 3, kWy = 4, kWz = 5;
constexpr int kM00 = 0, kM10 = 1, kM01 = 2, kM20 = 3, kM11 = 4, kM02 = 5;

/** m_ij of order i + j ≤ 2; 0 for a negative index (the terms it multiplies vanish). */
double rawMoment(const Moments& m, int i, int j) {
  if (i < 0 || j < 0) return 0.0;
  const double table[3][3] = {{m.m00, m.m01, m.m02}, {m.m10, m.m11, 0.0}, {m.m20, 0.0, 0.0}};
  return table[i][j];
}

}  // namespace

std::pair<int, int> momentOrder(int k) {
  static const std::pair<int, int> orders[6] = {{0, 0}, {1, 0}, {0, 1}, {2, 0}, {1, 1}, {0, 2}};
  return orders[k];
}

SurfaceSlopes surfaceSlopes(const std::vector<Eigen::Vector2d>& contour, const vpHomogeneousMatrix& wMp,
                            const SurfaceNormalModel& model, double tau) {
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d wtp = toEigen(wMp.getTranslationVector());
  SurfaceSlopes slopes;
  slopes.K.reserve(contour.size());
  for (std::size_t k = 0; k < contour.size(); ++k) {
    const Eigen::Vector3d wP = wtp + wRp.col(0) * contour[k].x() + wRp.col(1) * contour[k].y();
    const Eigen::Vector3d pn = wRp.transpose() * model.normal(wP, k);
    const double inPlane2 = pn.x() * pn.x() + pn.y() * pn.y();
    if (inPlane2 < tau * tau) ++slopes.grazing_points;
    slopes.K.push_back(pn.head<2>() * pn.z() / std::max(inPlane2, tau * tau));
  }
  return slopes;
}

MomentsInteraction inPlaneMomentsInteraction(const Moments& m) {
  MomentsInteraction Lm = MomentsInteraction::Zero();
  for (int k = 0; k < 6; ++k) {
    const auto [i, j] = momentOrder(k);
    Lm(k, kVx) = -i * rawMoment(m, i - 1, j);
    Lm(k, kVy) = -j * rawMoment(m, i, j - 1);
    Lm(k, kWz) = i * rawMoment(m, i - 1, j + 1) - j * rawMoment(m, i + 1, j - 1);
  }
  return Lm;
}

MomentsInteraction outOfPlaneMomentsInteraction(const std::vector<Eigen::Vector2d>& contour,
                                                const SurfaceSlopes& slopes) {
  MomentsInteraction Lm = MomentsInteraction::Zero();
  const std::size_t n = contour.size();
  const double orientation = signedArea(contour) < 0.0 ? -1.0 : 1.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& p = contour[k];
    // Trapezoidal rule on the closed polygon: the tangent element at vertex k.
    const Eigen::Vector2d d = orientation * 0.5 * (contour[(k + 1) % n] - contour[(k + n - 1) % n]);
    const Eigen::Vector2d& K = slopes.K[k];
    const double g = K.x() * d.y() - K.y() * d.x();  // Kx dy − Ky dx
    for (int r = 0; r < 6; ++r) {
      const auto [i, j] = momentOrder(r);
      const double f = std::pow(p.x(), i) * std::pow(p.y(), j);
      Lm(r, kVz) -= f * g;
      Lm(r, kWx) -= f * p.y() * g;
      Lm(r, kWy) += f * p.x() * g;
    }
  }
  return Lm;
}

Eigen::Matrix<double, 3, 6> centredMomentsInteraction(const Moments& m, const MomentsInteraction& Lm) {
  const double xg = m.m10 / m.m00, yg = m.m01 / m.m00;
  Eigen::Matrix<double, 3, 6> Lmu;
  Lmu.row(0) = Lm.row(kM20) - 2 * xg * Lm.row(kM10) + xg * xg * Lm.row(kM00);
  Lmu.row(1) = Lm.row(kM11) - yg * Lm.row(kM10) - xg * Lm.row(kM01) + xg * yg * Lm.row(kM00);
  Lmu.row(2) = Lm.row(kM02) - 2 * yg * Lm.row(kM01) + yg * yg * Lm.row(kM00);
  return Lmu;
}

Eigen::Matrix<double, 1, 6> L_xg(const Moments& m, const MomentsInteraction& Lm) {
  return (Lm.row(kM10) - m.m10 / m.m00 * Lm.row(kM00)) / m.m00;
}

Eigen::Matrix<double, 1, 6> L_yg(const Moments& m, const MomentsInteraction& Lm) {
  return (Lm.row(kM01) - m.m01 / m.m00 * Lm.row(kM00)) / m.m00;
}

Eigen::Matrix<double, 1, 6> L_alpha(const Moments& m, const Eigen::Matrix<double, 3, 6>& Lmu) {
  const double delta = m.mu20() - m.mu02(), mu11 = m.mu11();
  const double den = delta * delta + 4 * mu11 * mu11;
  if (!(den > 0.0)) return Eigen::Matrix<double, 1, 6>::Zero();
  const Eigen::Matrix<double, 1, 6> L_delta = Lmu.row(0) - Lmu.row(2);
  return (delta * Lmu.row(1) - mu11 * L_delta) / den;
}

Eigen::Matrix<double, 1, 6> L_l1(const Moments& m, const MomentsInteraction& Lm,
                                 const Eigen::Matrix<double, 3, 6>& Lmu) {
  const double a = m.m00, delta = m.mu20() - m.mu02(), mu11 = m.mu11();
  const double sigma = m.mu20() + m.mu02();
  const double r = std::sqrt(delta * delta + 4 * mu11 * mu11);
  const double u = 2 * (sigma + r) / a;
  const Eigen::Matrix<double, 1, 6> L_sigma = Lmu.row(0) + Lmu.row(2);
  const Eigen::Matrix<double, 1, 6> L_delta = Lmu.row(0) - Lmu.row(2);
  const Eigen::Matrix<double, 1, 6> L_r =
      r > 0.0 ? Eigen::Matrix<double, 1, 6>((delta * L_delta + 4 * mu11 * Lmu.row(1)) / r)
              : Eigen::Matrix<double, 1, 6>::Zero();
  const Eigen::Matrix<double, 1, 6> L_u = (2 * (L_sigma + L_r) - u * Lm.row(kM00)) / a;
  return L_u / (2 * std::sqrt(u));
}

FeaturesInteraction featuresInteraction(const Moments& m, const MomentsInteraction& Lm) {
  const Eigen::Matrix<double, 3, 6> Lmu = centredMomentsInteraction(m, Lm);
  FeaturesInteraction L;
  L.row(0) = L_xg(m, Lm);
  L.row(1) = L_yg(m, Lm);
  L.row(2) = L_alpha(m, Lmu);
  L.row(3) = Lm.row(kM00);
  L.row(4) = L_l1(m, Lm, Lmu);
  return L;
}

Interaction interactionMatrix(const std::vector<Eigen::Vector2d>& contour, const vpHomogeneousMatrix& wMp,
                              const SurfaceNormalModel& model, double tau) {
  return interactionMatrix(Moments::ofPolygon(contour), contour, wMp, model, tau);
}

Interaction interactionMatrix(const Moments& m, const std::vector<Eigen::Vector2d>& contour,
                              const vpHomogeneousMatrix& wMp, const SurfaceNormalModel& model, double tau) {
  if (contour.size() < 3 || !(m.m00 > 0.0))
    throw std::invalid_argument("interactionMatrix: the contour must be a polygon of positive area");
  const SurfaceSlopes slopes = surfaceSlopes(contour, wMp, model, tau);
  const MomentsInteraction Lm = inPlaneMomentsInteraction(m) + outOfPlaneMomentsInteraction(contour, slopes);
  Interaction result;
  result.L = featuresInteraction(m, Lm);
  result.diagnostics.contour_points = contour.size();
  result.diagnostics.grazing_points = slopes.grazing_points;
  return result;
}

double conditionNumber(const FeaturesInteraction& L) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(L)};
  const auto& sv = svd.singularValues();
  const double smallest = sv(sv.size() - 1);
  return smallest > 0.0 ? sv(0) / smallest : std::numeric_limits<double>::infinity();
}

bool nearSingular(double cond, double threshold) { return !(cond < threshold); }

}  // namespace usvs
