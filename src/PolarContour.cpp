#include "usvs/PolarContour.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "usvs/Error.h"
#include "usvs/Preprocessing.h"

namespace usvs {
namespace {

constexpr int kInteriorRings = 4;  ///< equal-area radial samples per ray for c_in
constexpr int kBandRings = 2;      ///< equal-area radial samples per ray for c_out

/** J at (u, v) by bilinear interpolation, coordinates clamped to the image (≥ 2 × 2). */
double sampleBilinear(const cv::Mat1f& J, double u, double v) {
  u = std::clamp(u, 0.0, double(J.cols - 1));
  v = std::clamp(v, 0.0, double(J.rows - 1));
  const int u0 = std::min(int(u), J.cols - 2), v0 = std::min(int(v), J.rows - 2);
  const double a = u - u0, b = v - v0;
  const float* r0 = J.ptr<float>(v0);
  const float* r1 = J.ptr<float>(v0 + 1);
  return (1 - b) * ((1 - a) * r0[u0] + a * r0[u0 + 1]) + b * ((1 - a) * r1[u0] + a * r1[u0 + 1]);
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

const char* toString(ContourStatus status) {
  switch (status) {
    case ContourStatus::converged: return "converged";
    case ContourStatus::not_converged: return "not_converged";
    case ContourStatus::collapsed: return "collapsed";
    case ContourStatus::left_image: return "left_image";
    case ContourStatus::low_contrast: return "low_contrast";
    case ContourStatus::weak_edge: return "weak_edge";
    case ContourStatus::not_star_shaped: return "not_star_shaped";
  }
  return "unknown";
}

PolarContour::PolarContour(const ContourConfig& config)
    : config_(config), h_(config.harmonics), n_(config.samples) {
  if (n_ < 4 * h_)
    throw InputError("contour.samples", "at least 4 × contour.harmonics = " + std::to_string(4 * h_),
                     std::to_string(n_));
  const int dim = 2 * h_ + 1;
  theta_.resize(n_);
  basis_.resize(n_, dim);
  for (int n = 0; n < n_; ++n) {
    theta_(n) = 2 * M_PI * n / n_;
    basis_(n, 0) = 1.0;
    for (int k = 1; k <= h_; ++k) {
      basis_(n, k) = std::cos(k * theta_(n));
      basis_(n, k + h_) = std::sin(k * theta_(n));
    }
  }
  // C_j = ∫φ_j², K_j from E_int and the area term (eqs. 5–6; see the header).
  const double a = config.length_weight, b = config.curvature_weight, l = config.area_weight;
  c_over_tau_.resize(dim);
  lhs_.resize(dim);
  c_over_tau_(0) = 2 * M_PI / config.step;
  lhs_(0) = c_over_tau_(0) + 2 * M_PI * (a + b + l);
  for (int k = 1; k <= h_; ++k) {
    const double k2 = double(k) * k;
    const double K = M_PI * (a * (1 + k2) + b * ((k2 + 1) * (k2 + 1) + 4 * k2) + l);
    c_over_tau_(k) = c_over_tau_(k + h_) = M_PI / config.step;
    lhs_(k) = lhs_(k + h_) = M_PI / config.step + K;
  }
  q_ = Eigen::VectorXd::Zero(dim);
  rho_.resize(n_);
  force_.resize(n_);
  Q_.resize(dim);
}

void PolarContour::initCircle(const Eigen::Vector2d& centre_px, double radius_px) {
  centre_ = centre_px;
  q_.setZero();
  q_(0) = radius_px;
}

void PolarContour::set(const Eigen::Vector2d& centre_px, const Eigen::VectorXd& q) {
  if (q.size() != q_.size()) throw std::invalid_argument("PolarContour::set: q must have 2h + 1 coefficients");
  centre_ = centre_px;
  q_ = q;
}

double PolarContour::rho(double theta) const {
  double r = q_(0);
  for (int k = 1; k <= h_; ++k) r += q_(k) * std::cos(k * theta) + q_(k + h_) * std::sin(k * theta);
  return r;
}

void PolarContour::regionMeans(const FloatImage& J, double& c_in, double& c_out) const {
  // The means skip a gap of 2σ + 1 px on each side of the curve: the blurred transition
  // would pull both means towards each other, and the half-way level off the boundary.
  const double gap = 2 * config_.smoothing_px + 1, band = config_.band_px;
  double sum_in = 0, w_in = 0, sum_out = 0, w_out = 0;
  for (int n = 0; n < n_; ++n) {
    const double r = std::max(rho_(n) - gap, 0.0), cu = basis_(n, 1), su = basis_(n, h_ + 1);
    const double r0 = std::max(rho_(n), 0.0) + gap, r1 = r0 + band;
    double s_in = 0, s_out = 0;
    for (int m = 0; m < kInteriorRings; ++m) {
      const double rm = r * std::sqrt((m + 0.5) / kInteriorRings);
      s_in += sampleBilinear(J.pixels, centre_.x() + rm * cu, centre_.y() + rm * su);
    }
    for (int m = 0; m < kBandRings; ++m) {
      const double rm = std::sqrt(r0 * r0 + (m + 0.5) / kBandRings * (r1 * r1 - r0 * r0));
      s_out += sampleBilinear(J.pixels, centre_.x() + rm * cu, centre_.y() + rm * su);
    }
    sum_in += r * r * s_in / kInteriorRings;
    w_in += r * r;
    sum_out += (r1 * r1 - r0 * r0) * s_out / kBandRings;
    w_out += r1 * r1 - r0 * r0;
  }
  c_in = w_in > 0 ? sum_in / w_in : 0.0;
  c_out = w_out > 0 ? sum_out / w_out : 0.0;
}

double PolarContour::polarity(double c_in, double c_out) const {
  if (config_.contrast == "dark") return -1.0;
  if (config_.contrast == "bright") return 1.0;
  return c_in >= c_out ? 1.0 : -1.0;
}

double PolarContour::step(const FloatImage& J) {
  rho_.noalias() = basis_ * q_;
  double c_in = 0, c_out = 0;
  regionMeans(J, c_in, c_out);
  const double s = polarity(c_in, c_out), contrast = std::abs(c_in - c_out), mid = 0.5 * (c_in + c_out);
  const double w = config_.region_weight_px;
  for (int n = 0; n < n_; ++n) {
    const double u = centre_.x() + rho_(n) * basis_(n, 1), v = centre_.y() + rho_(n) * basis_(n, h_ + 1);
    const double F = contrast > 0 ? w * s * (sampleBilinear(J.pixels, u, v) - mid) / contrast : 0.0;
    force_(n) = std::clamp(F, -w, w);
  }
  Q_.noalias() = basis_.transpose() * force_;
  Q_ *= 2 * M_PI / n_;
  const Eigen::VectorXd q_next = (c_over_tau_.cwiseProduct(q_) + Q_).cwiseQuotient(lhs_);
  const Eigen::VectorXd dq = q_next - q_;
  q_ = q_next;
  // Parseval on the samples: mean_θ Δρ² = Δq0² + ½ Σ_k Δq_k².
  return std::sqrt(dq(0) * dq(0) + 0.5 * dq.tail(2 * h_).squaredNorm());
}

double PolarContour::edgeSupport(const FloatImage& J, double polarity) const {
  const double half = 0.5 * config_.band_px;
  int support = 0;
  for (int n = 0; n < n_; ++n) {
    const double cu = basis_(n, 1), su = basis_(n, h_ + 1);
    const double r_in = std::max(rho_(n) - half, 0.0), r_out = rho_(n) + half;
    const double j_in = sampleBilinear(J.pixels, centre_.x() + r_in * cu, centre_.y() + r_in * su);
    const double j_out = sampleBilinear(J.pixels, centre_.x() + r_out * cu, centre_.y() + r_out * su);
    support += polarity * (j_in - j_out) > 0;
  }
  return double(support) / n_;
}

ContourReport PolarContour::check(const FloatImage& J, int iterations, bool moving) const {
  ContourReport r;
  r.iterations = iterations;
  rho_.noalias() = basis_ * q_;
  double c_in = 0, c_out = 0;
  regionMeans(J, c_in, c_out);
  r.contrast_db = contrastDb(config_, c_in, c_out);
  r.edge_support = edgeSupport(J, polarity(c_in, c_out));
  std::ostringstream msg;
  msg.precision(3);
  const double mean_rho = q_(0), min_rho = rho_.minCoeff();
  int outside = 0;
  for (const Eigen::Vector2d& p : pointsPx())
    outside += p.x() < -0.5 || p.y() < -0.5 || p.x() > J.pixels.cols - 0.5 || p.y() > J.pixels.rows - 0.5;
  const bool wrong_polarity = (config_.contrast == "dark" && r.contrast_db > 0) ||
                              (config_.contrast == "bright" && r.contrast_db < 0);
  if (mean_rho < config_.min_radius_px || min_rho <= 0) {
    r.status = ContourStatus::collapsed;
    msg << "contour collapsed: mean radius " << mean_rho << " px, smallest " << min_rho << " px (minimum "
        << config_.min_radius_px << " px)";
  } else if (outside > 0) {
    r.status = ContourStatus::left_image;
    msg << outside << " of " << n_ << " contour samples lie outside the " << J.pixels.cols << "x" << J.pixels.rows
        << " image";
  } else if (wrong_polarity || std::abs(r.contrast_db) < config_.min_contrast_db) {
    r.status = ContourStatus::low_contrast;
    msg << "inside/outside contrast " << r.contrast_db << " dB"
        << (wrong_polarity ? ", opposite to contour.contrast " + config_.contrast
                           : ", below contour.min_contrast_db " + std::to_string(config_.min_contrast_db));
  } else if (r.edge_support < config_.min_edge_support) {
    r.status = ContourStatus::weak_edge;
    msg << "only " << 100 * r.edge_support << " % of the contour samples see an edge (minimum "
        << 100 * config_.min_edge_support << " %)";
  } else if (moving) {
    r.status = ContourStatus::not_converged;
    msg << "still moving after " << iterations << " steps (contour.max_iterations)";
  } else {
    r.status = ContourStatus::converged;
    msg << "converged in " << iterations << " steps, contrast " << r.contrast_db << " dB, edge support "
        << 100 * r.edge_support << " %";
  }
  r.message = msg.str();
  return r;
}

ContourReport PolarContour::converge(const FloatImage& J) {
  int it = 0;
  bool moving = true;
  while (moving && it < config_.max_iterations) {
    moving = step(J) >= config_.tolerance_px;
    ++it;
    if (q_(0) < config_.min_radius_px) break;
  }
  return check(J, it, moving);
}

ContourReport PolarContour::segment(const FloatImage& J) {
  const ContourReport first = converge(J);
  if (!first.ok()) return first;
  if (!recentre()) {
    ContourReport r = first;
    r.status = ContourStatus::not_star_shaped;
    r.message = "the contour is not star-shaped about its centroid";
    return r;
  }
  ContourReport second = converge(J);
  second.iterations += first.iterations;
  return second;
}

ContourReport PolarContour::track(const FloatImage& J) {
  if (!recentre()) {
    ContourReport r;
    r.status = ContourStatus::not_star_shaped;
    r.message = "the previous contour is not star-shaped about its centroid";
    return r;
  }
  return converge(J);
}

bool PolarContour::recentre() {
  const std::vector<Eigen::Vector2d> p = pointsPx();
  const Moments m = momentsPx();
  if (!(m.m00 > 0)) return false;
  const Eigen::Vector2d c(m.m10 / m.m00, m.m01 / m.m00);
  // Star-shaped about c: every edge turns the same way (θ increasing) seen from c.
  for (int n = 0; n < n_; ++n)
    if (cross(p[n] - c, p[(n + 1) % n_] - c) <= 0) return false;
  // ρ about c on each ray θ_n: walk the edges in angular order from the one that holds
  // θ = 0 (ending at the vertex of smallest angle) and intersect.
  auto angleOf = [&](const Eigen::Vector2d& x) {
    const double a = std::atan2(x.y() - c.y(), x.x() - c.x());
    return a < 0 ? a + 2 * M_PI : a;
  };
  int first = 0;
  for (int n = 1; n < n_; ++n)
    if (angleOf(p[n]) < angleOf(p[first])) first = n;
  first = (first + n_ - 1) % n_;
  Eigen::VectorXd rho_new(n_);
  int edge = 0;
  for (int n = 0; n < n_; ++n) {
    const Eigen::Vector2d e(basis_(n, 1), basis_(n, h_ + 1));
    bool hit = false;
    while (!hit && edge < n_) {
      const Eigen::Vector2d& a = p[(first + edge) % n_];
      const Eigen::Vector2d d = p[(first + edge + 1) % n_] - a, ac = a - c;
      // Ray c + t e meets segment a + s d at s = (ac × e)/(e × d), t = (ac × d)/(e × d).
      const double den = cross(e, d);
      const double s = den != 0 ? cross(ac, e) / den : -1.0, t = den != 0 ? cross(ac, d) / den : -1.0;
      hit = s >= -1e-9 && s <= 1 + 1e-9 && t > 0;
      if (hit) rho_new(n) = rayToCurve(c, e, theta_((first + edge) % n_) + s * 2 * M_PI / n_);
      else ++edge;
    }
    if (!hit) return false;
  }
  centre_ = c;
  q_ = basis_.transpose() * rho_new * (2.0 / n_);
  q_(0) *= 0.5;
  return true;
}

double PolarContour::rayToCurve(const Eigen::Vector2d& c, const Eigen::Vector2d& e, double theta) const {
  // Newton on f(θ) = e × (x(θ) − c), f'(θ) = e × x'(θ), x' = ρ'(cos θ, sin θ) + ρ(−sin θ, cos θ).
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d r(std::cos(theta), std::sin(theta)), t(-r.y(), r.x());
    const double rho_t = rho(theta), drho = rhoDerivative(theta);
    const double f = cross(e, centre_ + rho_t * r - c), df = cross(e, drho * r + rho_t * t);
    if (df == 0) break;
    theta -= f / df;
  }
  return e.dot(centre_ + rho(theta) * Eigen::Vector2d(std::cos(theta), std::sin(theta)) - c);
}

double PolarContour::rhoDerivative(double theta) const {
  double d = 0;
  for (int k = 1; k <= h_; ++k) d += k * (q_(k + h_) * std::cos(k * theta) - q_(k) * std::sin(k * theta));
  return d;
}

std::vector<Eigen::Vector2d> PolarContour::pointsPx() const {
  const Eigen::VectorXd r = basis_ * q_;
  std::vector<Eigen::Vector2d> p(n_);
  for (int n = 0; n < n_; ++n) p[n] = centre_ + r(n) * Eigen::Vector2d(basis_(n, 1), basis_(n, h_ + 1));
  return p;
}

std::vector<Eigen::Vector2d> PolarContour::pointsProbe(const ImageGeometry& geometry) const {
  std::vector<Eigen::Vector2d> p = pointsPx();
  for (Eigen::Vector2d& x : p) x = geometry.toProbe(x);
  return p;
}

Moments PolarContour::momentsPx() const { return Moments::ofPolygon(pointsPx()); }

Moments PolarContour::momentsProbe(const ImageGeometry& geometry) const {
  return Moments::ofPolygon(pointsProbe(geometry));
}

FloatImage PolarContour::coverage(const ImageGeometry& geometry) const {
  constexpr int kSuper = 4, kShift = 8;
  cv::Mat1b fine(geometry.height * kSuper, geometry.width * kSuper, uchar(0));
  std::vector<cv::Point> poly;
  for (const Eigen::Vector2d& p : pointsPx()) {
    // Pixel centre u of the image is at (u + ½)·s − ½ on the fine grid.
    const double fu = (p.x() + 0.5) * kSuper - 0.5, fv = (p.y() + 0.5) * kSuper - 0.5;
    poly.emplace_back(int(std::lround(fu * (1 << kShift))), int(std::lround(fv * (1 << kShift))));
  }
  cv::fillPoly(fine, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255), cv::LINE_8, kShift);
  FloatImage cov(geometry);
  cv::Mat1f fine_f;
  fine.convertTo(fine_f, CV_32F, 1.0 / 255.0);
  cv::resize(fine_f, cov.pixels, cov.pixels.size(), 0, 0, cv::INTER_AREA);
  return cov;
}

}  // namespace usvs
