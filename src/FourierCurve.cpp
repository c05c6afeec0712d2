#include "usvs/FourierCurve.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace usvs {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

Eigen::MatrixXd fourierBasis(int M, int p, bool derivative) {
  Eigen::MatrixXd B(M, 2 * p + 1);
  for (int m = 0; m < M; ++m) {
    const double psi = 2 * M_PI * m / M;
    B(m, 0) = derivative ? 0.0 : 1.0;
    for (int k = 1; k <= p; ++k) {
      B(m, k) = derivative ? -k * std::sin(k * psi) : std::cos(k * psi);
      B(m, k + p) = derivative ? k * std::cos(k * psi) : std::sin(k * psi);
    }
  }
  return B;
}

FourierCurve::FourierCurve(int harmonics, int samples) : h_(harmonics), n_(samples) {
  theta_ = Eigen::VectorXd::LinSpaced(n_, 0.0, 2 * M_PI * (n_ - 1) / n_);
  basis_ = fourierBasis(n_, h_, false);
  basis_d_ = fourierBasis(n_, h_, true);
  basis_dd_ = basis_;
  for (int k = 1; k <= h_; ++k) {
    basis_dd_.col(k) *= -double(k) * k;
    basis_dd_.col(k + h_) *= -double(k) * k;
  }
  basis_dd_.col(0).setZero();
  dense_ = fourierBasis(4 * n_, h_, false);
  dense_d_ = fourierBasis(4 * n_, h_, true);
  q_ = Eigen::VectorXd::Zero(2 * h_ + 1);
}

void FourierCurve::initCircle(const Eigen::Vector2d& centre_px, double radius_px) {
  centre_ = centre_px;
  q_.setZero();
  q_(0) = radius_px;
}

void FourierCurve::set(const Eigen::Vector2d& centre_px, const Eigen::VectorXd& q) {
  if (q.size() != q_.size()) throw std::invalid_argument("FourierCurve::set: q must have 2h + 1 coefficients");
  centre_ = centre_px;
  q_ = q;
}

void FourierCurve::evaluate(double psi, double& r, double& dr) const {
  const std::complex<double> z1 = std::polar(1.0, psi);
  std::complex<double> z = 1.0;
  r = q_(0);
  dr = 0;
  for (int k = 1; k <= h_; ++k) {
    z *= z1;
    r += q_(k) * z.real() + q_(k + h_) * z.imag();
    dr += k * (q_(k + h_) * z.real() - q_(k) * z.imag());
  }
}

double FourierCurve::rho(double theta) const {
  double r = 0, dr = 0;
  evaluate(theta, r, dr);
  return r;
}

double FourierCurve::rmsRadial(const Eigen::VectorXd& dq) {
  return std::sqrt(dq(0) * dq(0) + 0.5 * dq.tail(dq.size() - 1).squaredNorm());
}

void FourierCurve::sampleDense(DenseSamples& s) const {
  s.rho.noalias() = dense_ * q_;
  s.drho.noalias() = dense_d_ * q_;
}

Eigen::Vector2d FourierCurve::centroidPx() const {
  // a = ½∮ρ² dψ, (m10, m01) about c = ⅓∮ρ³ (cos ψ, sin ψ) dψ: trigonometric polynomials of
  // degree ≤ 3h + 1 < 4N, so the rectangle rule on the 4N dense samples is exact.
  const Eigen::VectorXd r = dense_ * q_;
  const Eigen::ArrayXd r2 = r.array().square(), r3 = r2 * r.array();
  const double a = 0.5 * r2.sum();
  const Eigen::Vector2d m(r3.matrix().dot(dense_.col(1)) / 3, r3.matrix().dot(dense_.col(h_ + 1)) / 3);
  return centre_ + m / a;
}

bool FourierCurve::starShapedAbout(const Eigen::Vector2d& c, const DenseSamples& s) const {
  // x(ψ) − c = ρe − d, x'(ψ) = ρ'e + ρt (d = c − centre, e = (cos ψ, sin ψ), t = e⊥):
  // dφ/dψ = (x − c) × x' / |x − c|² = (ρ² − ρ d·e − ρ'(d × e)) / |ρe − d|².
  constexpr double kMargin = 0.1;
  const Eigen::Vector2d d = c - centre_;
  for (int m = 0; m < s.rho.size(); ++m) {
    const Eigen::Vector2d e(dense_(m, 1), dense_(m, h_ + 1));
    const double r = s.rho(m), dr = s.drho(m);
    const double num = r * r - r * d.dot(e) - dr * cross(d, e);
    if (num < kMargin * (r * e - d).squaredNorm()) return false;
  }
  return true;
}

Eigen::VectorXd FourierCurve::resampleAbout(const Eigen::Vector2d& c, const DenseSamples& s) const {
  // The polar angle φ_m of the dense samples about c increases with ψ_m (star-shaped):
  // bracket each ray θ_n between two samples, interpolate ψ, refine by Newton.
  const int M = int(s.rho.size());
  Eigen::VectorXd phi(M + 1);
  Eigen::Vector2d prev = centre_ + s.rho(0) * Eigen::Vector2d(dense_(0, 1), dense_(0, h_ + 1)) - c;
  phi(0) = std::atan2(prev.y(), prev.x());
  for (int m = 1; m <= M; ++m) {
    const int i = m % M;
    const Eigen::Vector2d x = centre_ + s.rho(i) * Eigen::Vector2d(dense_(i, 1), dense_(i, h_ + 1)) - c;
    phi(m) = phi(m - 1) + std::atan2(cross(prev, x), prev.dot(x));
    prev = x;
  }
  Eigen::VectorXd rho_new(n_);
  int m = 0;
  for (int k = 0; k < n_; ++k) {
    // Ray θ_n with n increasing from the first ray at or after φ_0, so that m only advances.
    const int n = (int(std::ceil((phi(0) < 0 ? phi(0) + 2 * M_PI : phi(0)) / (2 * M_PI) * n_)) + k) % n_;
    double target = theta_(n);
    while (target < phi(0)) target += 2 * M_PI;
    while (target >= phi(0) + 2 * M_PI) target -= 2 * M_PI;
    while (m < M - 1 && phi(m + 1) <= target) ++m;
    const double t = (target - phi(m)) / (phi(m + 1) - phi(m));
    const double psi = 2 * M_PI * (m + t) / M;
    rho_new(n) = rayToCurve(c, Eigen::Vector2d(basis_(n, 1), basis_(n, h_ + 1)), psi);
  }
  return rho_new;
}

bool FourierCurve::recentre() {
  sampleDense(dense_samples_);
  if (!(dense_samples_.rho.minCoeff() > 0)) return false;
  const Eigen::Vector2d g = centroidPx();
  for (double t : {1.0, 0.5, 0.25}) {
    const Eigen::Vector2d c = centre_ + t * (g - centre_);
    if (!starShapedAbout(c, dense_samples_)) continue;
    const Eigen::VectorXd rho_new = resampleAbout(c, dense_samples_);
    centre_ = c;
    q_.noalias() = basis_.transpose() * rho_new * (2.0 / n_);
    q_(0) *= 0.5;
    return true;
  }
  return true;
}

double FourierCurve::rayToCurve(const Eigen::Vector2d& c, const Eigen::Vector2d& e, double psi) const {
  // Newton on f(ψ) = e × (x(ψ) − c), f'(ψ) = e × x'(ψ), x' = ρ'(cos ψ, sin ψ) + ρ(−sin ψ, cos ψ).
  double r = 0, dr = 0;
  for (int i = 0; i < 3; ++i) {
    evaluate(psi, r, dr);
    const Eigen::Vector2d u(std::cos(psi), std::sin(psi)), t(-u.y(), u.x());
    const double f = cross(e, centre_ + r * u - c), df = cross(e, dr * u + r * t);
    if (df == 0) break;
    psi -= f / df;
  }
  evaluate(psi, r, dr);
  return e.dot(centre_ + r * Eigen::Vector2d(std::cos(psi), std::sin(psi)) - c);
}

std::vector<Eigen::Vector2d> FourierCurve::pointsPx() const {
  const Eigen::VectorXd r = basis_ * q_;
  std::vector<Eigen::Vector2d> p(n_);
  for (int n = 0; n < n_; ++n) p[n] = centre_ + r(n) * Eigen::Vector2d(basis_(n, 1), basis_(n, h_ + 1));
  return p;
}

std::vector<Eigen::Vector2d> FourierCurve::pointsProbe(const ImageGeometry& geometry) const {
  std::vector<Eigen::Vector2d> p = pointsPx();
  for (Eigen::Vector2d& x : p) x = geometry.toProbe(x);
  return p;
}

Moments FourierCurve::momentsAbout(const Eigen::Vector2d& origin, double scale) const {
  // About the centre, in polar coordinates: M_pq = ∮ ρ^(p+q+2)/(p+q+2) cos^p ψ sin^q ψ dψ.
  // The integrands are trigonometric polynomials of degree ≤ 5h + 3 < 4N (order p + q ≤ 3,
  // N ≥ 4h): the rectangle rule on the 4N dense samples is exact.
  const Eigen::ArrayXd r = (dense_ * q_).array() * scale;
  const Eigen::ArrayXd c = dense_.col(1).array(), s = dense_.col(h_ + 1).array();
  const Eigen::ArrayXd r2 = r.square(), r3 = r2 * r, r4 = r2 * r2, r5 = r4 * r;
  const double d = 2 * M_PI / double(r.size());
  Moments about;  // about the centre
  about.m00 = d * r2.sum() / 2;
  about.m10 = d * (r3 * c).sum() / 3;
  about.m01 = d * (r3 * s).sum() / 3;
  about.m20 = d * (r4 * c * c).sum() / 4;
  about.m11 = d * (r4 * c * s).sum() / 4;
  about.m02 = d * (r4 * s * s).sum() / 4;
  about.m30 = d * (r5 * c * c * c).sum() / 5;
  about.m21 = d * (r5 * c * c * s).sum() / 5;
  about.m12 = d * (r5 * c * s * s).sum() / 5;
  about.m03 = d * (r5 * s * s * s).sum() / 5;
  // Raw moments about the origin of the frame in which the centre is at `origin`.
  return about.translated(origin);
}

Moments FourierCurve::momentsPx() const { return momentsAbout(centre_, 1.0); }

Moments FourierCurve::momentsProbe(const ImageGeometry& geometry) const {
  return momentsAbout(geometry.toProbe(centre_), geometry.pixel_m);
}

FloatImage FourierCurve::coverage(const ImageGeometry& geometry) const {
  // Rasterised on the fine grid of kSuper × kSuper sub-pixels per pixel, only over the pixels of
  // the polygon's bounding box; each pixel is the fraction of its sub-pixels filled.
  constexpr int kSuper = 4, kShift = 8, kPixel = kSuper << kShift;
  FloatImage cov(geometry);
  std::vector<cv::Point> poly;
  const Eigen::VectorXd r = dense_ * q_;
  for (int m = 0; m < r.size(); ++m) {
    const Eigen::Vector2d p = centre_ + r(m) * Eigen::Vector2d(dense_(m, 1), dense_(m, h_ + 1));
    // Pixel centre u of the image is at (u + ½)·s − ½ on the fine grid.
    const double fu = (p.x() + 0.5) * kSuper - 0.5, fv = (p.y() + 0.5) * kSuper - 0.5;
    poly.emplace_back(int(std::lround(fu * (1 << kShift))), int(std::lround(fv * (1 << kShift))));
  }
  const cv::Rect box = cv::boundingRect(poly);
  const cv::Point lo(cvFloor(box.x / double(kPixel)) - 1, cvFloor(box.y / double(kPixel)) - 1);
  const cv::Point hi(cvCeil(box.br().x / double(kPixel)) + 2, cvCeil(box.br().y / double(kPixel)) + 2);
  const cv::Rect roi = cv::Rect(lo, hi) & cv::Rect(0, 0, geometry.width, geometry.height);
  if (roi.empty()) return cov;
  // The polygon shifted by a whole number of pixels rasterises as it would on the whole grid.
  for (cv::Point& f : poly) f -= roi.tl() * kPixel;
  cv::Mat1b fine(roi.height * kSuper, roi.width * kSuper, uchar(0));
  cv::fillPoly(fine, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_8, kShift);
  cv::Mat1f fine_f;
  fine.convertTo(fine_f, CV_32F, 1.0 / 255.0);
  cv::Mat1f window = cov.pixels(roi);  // resize writes into it: it has the size and type already
  cv::resize(fine_f, window, roi.size(), 0, 0, cv::INTER_AREA);
  return cov;
}

}  // namespace usvs
