#include "usvs/PolarContour.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <opencv2/imgproc.hpp>

#include "usvs/Error.h"
#include "usvs/Preprocessing.h"

namespace usvs {
namespace {

/** The force is linear in J up to kOutlierClamp·w: clamping it near ±w would cut the bright
 *  speckle's long tail on one side of the boundary only and bias the edge towards it. */
constexpr double kOutlierClamp = 8.0;
constexpr double kEdgeStepPx = 0.5;  ///< spacing of the edge fit's samples along a ray [px]
/** Ridge of the edge fit's normal equations, relative to their mean diagonal: keeps the
 *  step defined when some rays see no data (off the image). */
constexpr double kEdgeRidge = 1e-4;

/** J at (u0 + a, v0 + b) by bilinear interpolation of its 2 × 2 pixels from (u0, v0). */
inline double bilinear(const cv::Mat1f& J, int u0, int v0, double a, double b) {
  const float* r0 = J.ptr<float>(v0);
  const float* r1 = J.ptr<float>(v0 + 1);
  return (1 - b) * ((1 - a) * r0[u0] + a * r0[u0 + 1]) + b * ((1 - a) * r1[u0] + a * r1[u0 + 1]);
}

/** J at (u, v) by bilinear interpolation, coordinates clamped to the image (≥ 2 × 2). */
double sampleBilinear(const cv::Mat1f& J, double u, double v) {
  u = std::clamp(u, 0.0, double(J.cols - 1));
  v = std::clamp(v, 0.0, double(J.rows - 1));
  const int u0 = std::min(int(u), J.cols - 2), v0 = std::min(int(v), J.rows - 2);
  return bilinear(J, u0, v0, u - u0, v - v0);
}

/** J at (u, v) by bilinear interpolation, for 0 ≤ u < cols − 1 and 0 ≤ v < rows − 1 (no clamp). */
inline double interiorBilinear(const cv::Mat1f& J, double u, double v) {
  const int u0 = int(u), v0 = int(v);
  return bilinear(J, u0, v0, u - u0, v - v0);
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/** The M × (2p+1) Fourier basis φ_j(ψ_m) = 1, cos kψ_m (k = 1..p), sin kψ_m (k = 1..p) on
 *  the M angles ψ_m = 2πm/M; with \p derivative, dφ_j/dψ instead. */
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
    case ContourStatus::no_initial_circle: return "no_initial_circle";
  }
  return "unknown";
}

PolarContour::PolarContour(const ContourParameters& config)
    : config_(config), h_(config.harmonics), n_(config.samples) {
  if (n_ < 4 * h_)
    throw InputError("contour.samples", "at least 4 × contour.harmonics = " + std::to_string(4 * h_),
                     std::to_string(n_));
  const int dim = 2 * h_ + 1;
  theta_ = Eigen::VectorXd::LinSpaced(n_, 0.0, 2 * M_PI * (n_ - 1) / n_);
  basis_ = fourierBasis(n_, h_, false);
  dense_ = fourierBasis(4 * n_, h_, false);
  dense_d_ = fourierBasis(4 * n_, h_, true);
  basis_d_ = fourierBasis(n_, h_, true);
  basis_dd_ = basis_;
  for (int k = 1; k <= h_; ++k) {
    basis_dd_.col(k) *= -double(k) * k;
    basis_dd_.col(k + h_) *= -double(k) * k;
  }
  basis_dd_.col(0).setZero();
  mean_basis_ = fourierBasis(n_, std::min(config.mean_harmonics, (n_ - 1) / 2), false);
  mean_projection_ = (mean_basis_.transpose() * mean_basis_).ldlt().solve(mean_basis_.transpose());
  const double sigma_psf = config.psf_sigma_px, sigma_s = config.smoothing_px;
  blur_variance_ = sigma_psf * sigma_psf + sigma_s * sigma_s;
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
  // The edge fit's profile on t_k ∈ [−2σ_e, 2σ_e] by 0.5 px (eq. E).
  const double sigma_e = config.edge_fit.sigma_px;
  const int reach = int(std::ceil(2 * sigma_e / kEdgeStepPx));
  edge_t_ = Eigen::VectorXd::LinSpaced(2 * reach + 1, -reach * kEdgeStepPx, reach * kEdgeStepPx);
  edge_Phi_ = edge_t_.unaryExpr([&](double t) { return 0.5 * std::erfc(-t / (sigma_e * std::sqrt(2.0))); });
  edge_dPhi_ = edge_t_.unaryExpr(
      [&](double t) { return std::exp(-0.5 * t * t / (sigma_e * sigma_e)) / (sigma_e * std::sqrt(2 * M_PI)); });
  dense_2h_ = fourierBasis(4 * n_, 2 * h_, false);
  for (Eigen::VectorXd* v : {&edge_num_, &edge_den_}) v->resize(4 * n_);
  q_ = Eigen::VectorXd::Zero(dim);
  for (Eigen::VectorXd* v : {&rho_, &drho_, &ddrho_, &offset_, &force_, &cin_, &cout_}) v->resize(n_);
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

void PolarContour::evaluate(double psi, double& r, double& dr) const {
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

double PolarContour::rho(double theta) const {
  double r = 0, dr = 0;
  evaluate(theta, r, dr);
  return r;
}

void PolarContour::regionMeans(const FloatImage& J, Means means) const {
  // The means skip a gap of 2σ + 1 px on each side of the curve: the blurred transition
  // would pull both means towards each other, and the half-way level off the boundary.
  const double gap = 2 * config_.smoothing_px + 1, band = config_.band_px;
  double sum_in = 0, w_in = 0;
  for (int n = 0; n < n_; ++n) {
    const double cu = basis_(n, 1), su = basis_(n, h_ + 1);
    const double r_in1 = std::max(rho_(n) - gap, 0.0);
    const double r_in0 = means == Means::capture ? 0.0 : std::max(r_in1 - band, 0.0);
    const double r_out0 = std::max(rho_(n), 0.0) + gap, r_out1 = r_out0 + band;
    // Equal-area radial samples of the annuli [r0, r1] along the ray.
    auto annulus = [&](double r0, double r1, int rings) {
      double s = 0;
      for (int m = 0; m < rings; ++m) {
        const double rm = std::sqrt(r0 * r0 + (m + 0.5) / rings * (r1 * r1 - r0 * r0));
        s += sampleBilinear(J.pixels, centre_.x() + rm * cu, centre_.y() + rm * su);
      }
      return s / rings;
    };
    cin_(n) = annulus(r_in0, r_in1, means == Means::capture ? kInteriorRings : kBandRings);
    cout_(n) = annulus(r_out0, r_out1, kBandRings);
    const double a_in = r_in1 * r_in1 - r_in0 * r_in0;
    sum_in += a_in * cin_(n);
    w_in += a_in;
  }
  if (means == Means::capture)
    cin_.setConstant(w_in > 0 ? sum_in / w_in : 0.0);
  else
    cin_ = mean_basis_ * (mean_projection_ * cin_);
  cout_ = mean_basis_ * (mean_projection_ * cout_);
}

double PolarContour::polarity(double c_in, double c_out) const {
  if (config_.contrast == ContrastKind::dark) return -1.0;
  if (config_.contrast == ContrastKind::bright) return 1.0;
  return c_in >= c_out ? 1.0 : -1.0;
}

void PolarContour::halfLevelOffsets() const {
  // b = ½σ_b²κ / cos γ, κ = (ρ² + 2ρ'² − ρρ'')/(ρ² + ρ'²)^(3/2), cos γ = ρ/(ρ² + ρ'²)^(1/2).
  const double sigma_b = std::sqrt(blur_variance_);
  drho_.noalias() = basis_d_ * q_;
  ddrho_.noalias() = basis_dd_ * q_;
  for (int n = 0; n < n_; ++n) {
    const double r = rho_(n), dr = drho_(n), speed2 = r * r + dr * dr;
    const double b = r > 0 ? 0.5 * blur_variance_ * (speed2 + dr * dr - r * ddrho_(n)) / (r * speed2) : 0.0;
    offset_(n) = std::clamp(b, -sigma_b, sigma_b);
  }
}

double PolarContour::step(const FloatImage& J, Means means) {
  rho_.noalias() = basis_ * q_;
  halfLevelOffsets();
  regionMeans(J, means);
  const double s = polarity(cin_.mean(), cout_.mean()), contrast = s * (cin_.mean() - cout_.mean());
  const double w = config_.region_weight_px, W = J.pixels.cols - 0.5, H = J.pixels.rows - 0.5;
  for (int n = 0; n < n_; ++n) {
    const double r = rho_(n) - offset_(n);
    const double u = centre_.x() + r * basis_(n, 1), v = centre_.y() + r * basis_(n, h_ + 1);
    const bool in_image = u >= -0.5 && v >= -0.5 && u <= W && v <= H;
    const double delta = std::max(s * (cin_(n) - cout_(n)), 0.5 * contrast);
    const double F = in_image ? w * s * (sampleBilinear(J.pixels, u, v) - 0.5 * (cin_(n) + cout_(n))) / delta : -w;
    force_(n) = contrast > 0 ? std::clamp(F, -kOutlierClamp * w, kOutlierClamp * w) : 0.0;
  }
  Q_.noalias() = basis_.transpose() * force_;
  Q_ *= 2 * M_PI / n_;
  if (means == Means::capture) {
    // Capture: only the first harmonics move, the curve cannot catch on speckle.
    const int hc = std::min(config_.capture_harmonics, h_);
    Q_.segment(1 + hc, h_ - hc).setZero();
    Q_.tail(h_ - hc).setZero();
  }
  const Eigen::VectorXd q_next = (c_over_tau_.cwiseProduct(q_) + Q_).cwiseQuotient(lhs_);
  Eigen::VectorXd dq = q_next - q_;
  // Parseval on the samples: mean_θ Δρ² = Δq0² + ½ Σ_k Δq_k²; the step is limited to an RMS
  // radial motion of w, after the projection, so that the force stays linear in J.
  const double rms = std::sqrt(dq(0) * dq(0) + 0.5 * dq.tail(2 * h_).squaredNorm());
  if (rms > w) dq *= w / rms;
  q_ += dq;
  return std::min(rms, w);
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
  regionMeans(J, Means::capture);
  const double c_in = cin_(0), c_out = cout_.mean();
  r.contrast_db = contrastDb(config_, c_in, c_out);
  r.edge_support = edgeSupport(J, polarity(c_in, c_out));
  std::ostringstream msg;
  msg.precision(3);
  const double mean_rho = q_(0), min_rho = rho_.minCoeff();
  // A sample within 1 px of the border: the object is cut by it (the force keeps the curve in).
  int outside = 0;
  for (const Eigen::Vector2d& p : pointsPx()) outside += J.geometry.borderDistance(p) < 0.5;
  const bool wrong_polarity = (config_.contrast == ContrastKind::dark && r.contrast_db > 0) ||
                              (config_.contrast == ContrastKind::bright && r.contrast_db < 0);
  if (mean_rho < config_.min_radius_px) {
    r.status = ContourStatus::collapsed;
    msg << "contour collapsed: mean radius " << mean_rho << " px (minimum " << config_.min_radius_px << " px)";
  } else if (outside > 0) {
    r.status = ContourStatus::left_image;
    msg << outside << " of " << n_ << " contour samples lie on or outside the border of the " << J.pixels.cols << "x"
        << J.pixels.rows << " image";
  } else if (min_rho <= 0) {
    r.status = ContourStatus::collapsed;
    msg << "contour collapsed: it crosses its centre (smallest radius " << min_rho << " px)";
  } else if (wrong_polarity || std::abs(r.contrast_db) < config_.min_contrast_db) {
    r.status = ContourStatus::low_contrast;
    msg << "inside/outside contrast " << r.contrast_db << " dB"
        << (wrong_polarity ? ", opposite to contour.contrast " + std::string(toString(config_.contrast))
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

int PolarContour::evolve(const FloatImage& J, Means means, double tolerance_px, bool& moving) {
  int it = 0;
  moving = true;
  while (moving && it < config_.max_iterations && q_(0) >= config_.min_radius_px) {
    moving = step(J, means) >= tolerance_px;
    ++it;
  }
  return it;
}

void PolarContour::fitEdge(const IntensityMaps& maps) {
  const cv::Mat1f& P = maps.linear.pixels;
  const double W = P.cols - 1.0, H = P.rows - 1.0;
  const int M = int(dense_.rows()), K = int(edge_t_.size());
  // The local means of the converged curve: the fit moves it by a fraction of a pixel, far
  // less than the gap of the bands from the curve.
  rho_.noalias() = basis_ * q_;
  regionMeans(maps.smoothed, Means::local);
  for (int it = 0; it < config_.edge_fit.iterations; ++it) {
    rho_dense_.noalias() = dense_ * q_;
    for (int m = 0; m < M; ++m) {
      const int n = ((m + 2) / 4) % n_;  // the contour sample nearest to the ray: its local means
      const double c_in = cin_(n), d = cout_(n) - cin_(n), floor = config_.edge_fit.noise_floor * std::abs(d);
      const double cu = dense_(m, 1), su = dense_(m, h_ + 1);
      const double u0 = centre_.x() + rho_dense_(m) * cu, v0 = centre_.y() + rho_dense_(m) * su;
      // Whether the whole ray segment lies on the image (then no test per sample).
      auto inside = [&](double t) {
        const double u = u0 + t * cu, v = v0 + t * su;
        return rho_dense_(m) + t > 0 && u >= 0 && v >= 0 && u < W && v < H;
      };
      const bool all_inside = inside(edge_t_(0)) && inside(edge_t_(K - 1));
      double num = 0, den = 0;
      for (int k = 0; k < K; ++k) {
        if (!all_inside && !inside(edge_t_(k))) continue;
        const double mu = c_in + d * edge_Phi_(k), dmu = -d * edge_dPhi_(k);  // μ and ∂μ/∂δ at δ = 0
        const double sd = 1.0 / (std::abs(mu) + floor), w = sd * sd;
        num += w * (interiorBilinear(P, u0 + edge_t_(k) * cu, v0 + edge_t_(k) * su) - mu) * dmu;
        den += w * dmu * dmu;
      }
      edge_num_(m) = num;
      edge_den_(m) = den;
    }
    gramOfWeights(edge_den_, edge_normal_);
    const double trace = edge_normal_.trace();
    if (!(trace > 0)) return;  // no contrast, or no ray on the image: nothing to fit
    edge_normal_.diagonal().array() += kEdgeRidge * trace / edge_normal_.rows();
    edge_rhs_.noalias() = dense_.transpose() * edge_num_;
    edge_llt_.compute(edge_normal_);
    Eigen::VectorXd dq = edge_llt_.solve(edge_rhs_);
    if (edge_llt_.info() != Eigen::Success || !dq.allFinite()) return;
    // At most 1 px RMS of radial motion per step (Parseval, as in step()).
    const double rms = std::sqrt(dq(0) * dq(0) + 0.5 * dq.tail(2 * h_).squaredNorm());
    if (rms > 1.0) dq /= rms;
    q_ += dq;
  }
}

void PolarContour::gramOfWeights(const Eigen::VectorXd& w, Eigen::MatrixXd& A) const {
  // Σ_m w_m φ_i φ_j from the trigonometric sums C_j = Σ w cos jψ, S_j = Σ w sin jψ (j ≤ 2h):
  // cos kψ cos lψ = ½(cos (k−l)ψ + cos (k+l)ψ), sin kψ sin lψ = ½(cos (k−l)ψ − cos (k+l)ψ),
  // cos kψ sin lψ = ½(sin (l+k)ψ + sin (l−k)ψ).
  edge_sums_.noalias() = dense_2h_.transpose() * w;
  const int h2 = 2 * h_;
  auto C = [&](int j) { return edge_sums_(std::abs(j)); };
  auto S = [&](int j) { return j == 0 ? 0.0 : j > 0 ? edge_sums_(h2 + j) : -edge_sums_(h2 - j); };
  A.resize(2 * h_ + 1, 2 * h_ + 1);
  A(0, 0) = C(0);
  for (int k = 1; k <= h_; ++k) {
    A(0, k) = A(k, 0) = C(k);
    A(0, k + h_) = A(k + h_, 0) = S(k);
    for (int l = 1; l <= h_; ++l) {
      A(k, l) = 0.5 * (C(k - l) + C(k + l));
      A(k + h_, l + h_) = 0.5 * (C(k - l) - C(k + l));
      A(k, l + h_) = A(l + h_, k) = 0.5 * (S(l + k) + S(l - k));
    }
  }
}

ContourReport PolarContour::converge(const IntensityMaps& maps) {
  bool moving = true;
  const int it = evolve(maps.smoothed, Means::local, config_.tolerance_px, moving);
  if (!moving) fitEdge(maps);
  return check(maps.smoothed, it, moving);
}

ContourReport PolarContour::segment(const IntensityMaps& maps) {
  bool moving = true;
  const int capture = evolve(maps.smoothed, Means::capture, config_.capture_tolerance_px, moving);
  ContourReport r = track(maps);
  r.iterations += capture;
  return r;
}

ContourReport PolarContour::track(const IntensityMaps& maps) {
  if (!recentre()) {
    ContourReport r;
    r.status = ContourStatus::not_star_shaped;
    r.message = "the contour crosses its own centre (ρ ≤ 0 somewhere): it cannot be re-centred";
    return r;
  }
  return converge(maps);
}

Eigen::Vector2d PolarContour::centroidPx() const {
  // a = ½∮ρ² dψ, (m10, m01) about c = ⅓∮ρ³ (cos ψ, sin ψ) dψ: trigonometric polynomials of
  // degree ≤ 3h + 1 < 4N, so the rectangle rule on the 4N dense samples is exact.
  const Eigen::VectorXd r = dense_ * q_;
  const Eigen::ArrayXd r2 = r.array().square(), r3 = r2 * r.array();
  const double a = 0.5 * r2.sum();
  const Eigen::Vector2d m(r3.matrix().dot(dense_.col(1)) / 3, r3.matrix().dot(dense_.col(h_ + 1)) / 3);
  return centre_ + m / a;
}

bool PolarContour::starShapedAbout(const Eigen::Vector2d& c) const {
  // x(ψ) − c = ρe − d, x'(ψ) = ρ'e + ρt (d = c − centre, e = (cos ψ, sin ψ), t = e⊥):
  // dφ/dψ = (x − c) × x' / |x − c|² = (ρ² − ρ d·e − ρ'(d × e)) / |ρe − d|².
  constexpr double kMargin = 0.1;
  const Eigen::Vector2d d = c - centre_;
  for (int m = 0; m < rho_dense_.size(); ++m) {
    const Eigen::Vector2d e(dense_(m, 1), dense_(m, h_ + 1));
    const double r = rho_dense_(m), dr = drho_dense_(m);
    const double num = r * r - r * d.dot(e) - dr * cross(d, e);
    if (num < kMargin * (r * e - d).squaredNorm()) return false;
  }
  return true;
}

Eigen::VectorXd PolarContour::resampleAbout(const Eigen::Vector2d& c) const {
  // The polar angle φ_m of the dense samples about c increases with ψ_m (star-shaped):
  // bracket each ray θ_n between two samples, interpolate ψ, refine by Newton.
  const int M = int(rho_dense_.size());
  Eigen::VectorXd phi(M + 1);
  Eigen::Vector2d prev = centre_ + rho_dense_(0) * Eigen::Vector2d(dense_(0, 1), dense_(0, h_ + 1)) - c;
  phi(0) = std::atan2(prev.y(), prev.x());
  for (int m = 1; m <= M; ++m) {
    const int i = m % M;
    const Eigen::Vector2d x = centre_ + rho_dense_(i) * Eigen::Vector2d(dense_(i, 1), dense_(i, h_ + 1)) - c;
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
    const double s = (target - phi(m)) / (phi(m + 1) - phi(m));
    const double psi = 2 * M_PI * (m + s) / M;
    rho_new(n) = rayToCurve(c, Eigen::Vector2d(basis_(n, 1), basis_(n, h_ + 1)), psi);
  }
  return rho_new;
}

bool PolarContour::recentre() {
  rho_dense_.noalias() = dense_ * q_;
  drho_dense_.noalias() = dense_d_ * q_;
  if (!(rho_dense_.minCoeff() > 0)) return false;
  const Eigen::Vector2d g = centroidPx();
  for (double t : {1.0, 0.5, 0.25}) {
    const Eigen::Vector2d c = centre_ + t * (g - centre_);
    if (!starShapedAbout(c)) continue;
    const Eigen::VectorXd rho_new = resampleAbout(c);
    centre_ = c;
    q_.noalias() = basis_.transpose() * rho_new * (2.0 / n_);
    q_(0) *= 0.5;
    return true;
  }
  return true;
}

double PolarContour::rayToCurve(const Eigen::Vector2d& c, const Eigen::Vector2d& e, double psi) const {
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

Moments PolarContour::momentsAbout(const Eigen::Vector2d& origin, double scale) const {
  // About the centre, in polar coordinates: M_pq = ∮ ρ^(p+q+2)/(p+q+2) cos^p ψ sin^q ψ dψ.
  // The integrands are trigonometric polynomials of degree ≤ 4h + 2 < 4N: the rectangle
  // rule on the 4N dense samples is exact.
  const Eigen::ArrayXd r = (dense_ * q_).array() * scale;
  const Eigen::ArrayXd c = dense_.col(1).array(), s = dense_.col(h_ + 1).array();
  const Eigen::ArrayXd r2 = r.square(), r3 = r2 * r, r4 = r2 * r2;
  const double d = 2 * M_PI / double(r.size());
  const double M00 = d * r2.sum() / 2, M10 = d * (r3 * c).sum() / 3, M01 = d * (r3 * s).sum() / 3;
  const double M20 = d * (r4 * c * c).sum() / 4, M11 = d * (r4 * c * s).sum() / 4, M02 = d * (r4 * s * s).sum() / 4;
  // Raw moments about the origin of the frame in which the centre is at `origin`.
  const double x = origin.x(), y = origin.y();
  Moments m;
  m.m00 = M00;
  m.m10 = M10 + x * M00;
  m.m01 = M01 + y * M00;
  m.m20 = M20 + 2 * x * M10 + x * x * M00;
  m.m11 = M11 + x * M01 + y * M10 + x * y * M00;
  m.m02 = M02 + 2 * y * M01 + y * y * M00;
  return m;
}

Moments PolarContour::momentsPx() const { return momentsAbout(centre_, 1.0); }

Moments PolarContour::momentsProbe(const ImageGeometry& geometry) const {
  return momentsAbout(geometry.toProbe(centre_), geometry.pixel_m);
}

FloatImage PolarContour::coverage(const ImageGeometry& geometry) const {
  constexpr int kSuper = 4, kShift = 8;
  cv::Mat1b fine(geometry.height * kSuper, geometry.width * kSuper, uchar(0));
  std::vector<cv::Point> poly;
  const Eigen::VectorXd r = dense_ * q_;
  for (int m = 0; m < r.size(); ++m) {
    const Eigen::Vector2d p = centre_ + r(m) * Eigen::Vector2d(dense_(m, 1), dense_(m, h_ + 1));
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
