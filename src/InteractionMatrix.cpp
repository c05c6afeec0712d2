#include "usvs/InteractionMatrix.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/SVD>
#include <opencv2/core.hpp>

#include "usvs/Pose.h"

namespace usvs {

namespace {

constexpr int kVx = 0, kVy = 1, kVz = 2, kWx = 3, kWy = 4, kWz = 5;
constexpr int kM00 = 0, kM10 = 1, kM01 = 2, kM20 = 3, kM11 = 4, kM02 = 5;
constexpr int kMoments = MomentsInteraction::RowsAtCompileTime;

/** Row of m_kl in a MomentsInteraction, k + l ≤ 3. */
int momentRow(int k, int l) {
  static const int rows[4][4] = {{0, 2, 5, 9}, {1, 4, 8, -1}, {3, 7, -1, -1}, {6, -1, -1, -1}};
  return rows[k][l];
}

}  // namespace

std::pair<int, int> momentOrder(int k) {
  static const std::pair<int, int> orders[kMoments] = {{0, 0}, {1, 0}, {0, 1}, {2, 0}, {1, 1},
                                                       {0, 2}, {3, 0}, {2, 1}, {1, 2}, {0, 3}};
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
  for (int k = 0; k < kMoments; ++k) {
    const auto [i, j] = momentOrder(k);
    Lm(k, kVx) = -i * m.raw(i - 1, j);
    Lm(k, kVy) = -j * m.raw(i, j - 1);
    Lm(k, kWz) = i * m.raw(i - 1, j + 1) - j * m.raw(i + 1, j - 1);
  }
  return Lm;
}

std::vector<Eigen::Vector2d> centralTangents(const std::vector<Eigen::Vector2d>& contour) {
  const std::size_t n = contour.size();
  const double orientation = signedArea(contour) < 0.0 ? -1.0 : 1.0;
  std::vector<Eigen::Vector2d> d(n);
  for (std::size_t k = 0; k < n; ++k) d[k] = orientation * 0.5 * (contour[(k + 1) % n] - contour[(k + n - 1) % n]);
  return d;
}

std::vector<Eigen::Vector2d> spectralTangents(const std::vector<Eigen::Vector2d>& contour) {
  const int n = static_cast<int>(contour.size());
  const double orientation = signedArea(contour) < 0.0 ? -1.0 : 1.0;
  // z_k = x_k + i y_k; Z_m its DFT; x'(t) Δt with Δt = 2π/N multiplies Z_m by i·m·2π/N
  // (m the signed frequency, the Nyquist term of an even N dropped), then the inverse DFT.
  cv::Mat z(n, 1, CV_64FC2), Z;
  for (int k = 0; k < n; ++k) z.at<cv::Vec2d>(k) = {contour[k].x(), contour[k].y()};
  cv::dft(z, Z);
  for (int m = 0; m < n; ++m) {
    const int freq = m <= (n - 1) / 2 ? m : m - n;
    const bool nyquist = 2 * m == n;
    const double w = nyquist ? 0.0 : 2 * M_PI * freq / n;
    const cv::Vec2d c = Z.at<cv::Vec2d>(m);
    Z.at<cv::Vec2d>(m) = {-w * c[1], w * c[0]};  // i·w·c
  }
  cv::dft(Z, z, cv::DFT_INVERSE | cv::DFT_SCALE);
  std::vector<Eigen::Vector2d> d(n);
  for (int k = 0; k < n; ++k) d[k] = orientation * Eigen::Vector2d(z.at<cv::Vec2d>(k)[0], z.at<cv::Vec2d>(k)[1]);
  return d;
}

MomentsInteraction outOfPlaneMomentsInteraction(const std::vector<Eigen::Vector2d>& contour,
                                                const SurfaceSlopes& slopes, const std::vector<Eigen::Vector2d>& d) {
  MomentsInteraction Lm = MomentsInteraction::Zero();
  for (std::size_t k = 0; k < contour.size(); ++k) {
    const Eigen::Vector2d& p = contour[k];
    const Eigen::Vector2d& K = slopes.K[k];
    const double g = K.x() * d[k].y() - K.y() * d[k].x();  // Kx dy − Ky dx
    for (int r = 0; r < kMoments; ++r) {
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

InteractionRow L_mu(const Moments& m, const MomentsInteraction& Lm, int p, int q) {
  const double xg = m.m10 / m.m00, yg = m.m01 / m.m00;
  InteractionRow row = InteractionRow::Zero();
  for (int k = 0; k <= p; ++k)
    for (int l = 0; l <= q; ++l)
      row += binomial(p, k) * binomial(q, l) * std::pow(-xg, p - k) * std::pow(-yg, q - l) * Lm.row(momentRow(k, l));
  if (p > 0) row -= p * m.mu(p - 1, q) * L_xg(m, Lm);
  if (q > 0) row -= q * m.mu(p, q - 1) * L_yg(m, Lm);
  return row;
}

InteractionRow L_skew(const Moments& m, const MomentsInteraction& Lm) {
  const double P = m.mu(3, 0) + m.mu(1, 2), Q = m.mu(2, 1) + m.mu(0, 3);
  const double r = std::hypot(P, Q);
  if (!(r > 0.0)) return InteractionRow::Zero();
  const double a = m.m00, a52 = std::pow(a, 2.5);
  const InteractionRow L_P = L_mu(m, Lm, 3, 0) + L_mu(m, Lm, 1, 2);
  const InteractionRow L_Q = L_mu(m, Lm, 2, 1) + L_mu(m, Lm, 0, 3);
  return (P * L_P + Q * L_Q) / (r * a52) - 2.5 * (r / a52) * Lm.row(kM00) / a;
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
                              const vpHomogeneousMatrix& wMp, const SurfaceNormalModel& model, double tau,
                              bool skew_row) {
  if (contour.size() < 3 || !(m.m00 > 0.0))
    throw std::invalid_argument("interactionMatrix: the contour must be a polygon of positive area");
  const SurfaceSlopes slopes = surfaceSlopes(contour, wMp, model, tau);
  const MomentsInteraction in_plane = inPlaneMomentsInteraction(m);
  const MomentsInteraction Lm = in_plane + outOfPlaneMomentsInteraction(contour, slopes, centralTangents(contour));
  Interaction result;
  result.L = featuresInteraction(m, Lm);
  if (skew_row)
    result.L_skew = L_skew(m, in_plane + outOfPlaneMomentsInteraction(contour, slopes, spectralTangents(contour)));
  result.diagnostics.contour_points = contour.size();
  result.diagnostics.grazing_points = slopes.grazing_points;
  return result;
}

Eigen::MatrixXd featureRows(const Interaction& interaction, int count) {
  Eigen::MatrixXd L(count, 6);
  L.topRows<5>() = interaction.L;
  if (count > 5) L.row(5) = interaction.L_skew;
  return L;
}

double conditionNumber(const Eigen::MatrixXd& L) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{L};
  const auto& sv = svd.singularValues();
  const double smallest = sv(sv.size() - 1);
  return smallest > 0.0 ? sv(0) / smallest : std::numeric_limits<double>::infinity();
}

bool nearSingular(double cond, double threshold) { return !(cond < threshold); }

}  // namespace usvs
