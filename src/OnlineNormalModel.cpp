#include "usvs/OnlineNormalModel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "usvs/Pose.h"

namespace usvs {

namespace {

/** Regressors φ of the height field (3), in this order. */
constexpr int kA1 = 1, kSigma = 3, kRegressors = 6;
using Regressors = Eigen::Matrix<double, kRegressors, 1>;
using Normal = Eigen::Matrix<double, kRegressors, kRegressors>;

/** Relative Tikhonov term added to the normal matrix of (4): keeps it invertible (a still
 *  probe gives z ≡ 0) and moves a well-posed fit by ~1e-10 only. */
constexpr double kRidge = 1e-10;

/** Below this length [m] two contour points are taken as coincident: no tangent. */
constexpr double kCoincident = 1e-12;

/** One sample (2) in the local frame (1) of a contour point, with its forgetting weight. */
struct Sample {
  double u = 0, w = 0, z = 0;  ///< [m]
  double weight = 1;           ///< κ λ^age
};

/** The local frame (1) at a contour point. */
struct LocalFrame {
  Eigen::Vector3d origin, e_t, e_m, e_z;
  bool valid = false;
};

/** The height field (3) fitted by (4): its coefficients and the excitation (6). */
struct HeightFit {
  Regressors theta = Regressors::Zero();  ///< (a0, a1, a2, σ, b, c) scaled as in regressors()
  double excitation_m = 0.0;
  bool finite = false;
};

/** φ of (3) in units of the neighbourhood radius r: (1, u/r, (u/r)², z/r, uz/r², (z/r)²),
 *  so that a1 and σ are the coefficients themselves (dimensionless slopes). */
Regressors regressors(const Sample& s, double r) {
  const double u = s.u / r, z = s.z / r;
  Regressors phi;
  phi << 1.0, u, u * u, z, u * z, z * z;
  return phi;
}

/** Index of the point of the closed contour \p points nearest to \p wP: the best of every
 *  s-th point (s ≈ N/16), then a descent to the nearest neighbour that is no closer. Exact
 *  when the squared distance along the contour has a single minimum in the winning stride,
 *  which holds for points near a smooth contour (the key frames of one direction lie within
 *  a few millimetres of each other); O(N/s + s) instead of O(N). */
std::size_t nearestIndex(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& wP) {
  const std::size_t N = points.size();
  const std::size_t stride = std::max<std::size_t>(1, N / 16);
  std::size_t best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < N; j += stride) {
    const double d2 = (points[j] - wP).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = j;
    }
  }
  for (const std::size_t step : {std::size_t(1), N - 1}) {  // forwards, then backwards
    for (std::size_t j = (best + step) % N; j != best; j = (j + step) % N) {
      const double d2 = (points[j] - wP).squaredNorm();
      if (!(d2 < best_d2)) break;
      best_d2 = d2;
      best = j;
    }
  }
  return best;
}

/** Huber's weight ψ(r)/r for threshold δ: 1 inside, δ/|r| outside. */
double huberWeight(double residual, double delta) {
  const double a = std::abs(residual);
  return a <= delta ? 1.0 : delta / a;
}

/** (4) and (6): robust weighted least squares of w on φ(u, z). The regressors are stacked
 *  once into Φ (S×6); each pass forms M = Φᵀ diag(ω) Φ and Φᵀ diag(ω) w/r as matrix products. */
HeightFit fitHeight(const std::vector<Sample>& samples, const OnlineModelConfig& config) {
  const double r = config.neighbourhood_radius_m;
  const Eigen::Index S = static_cast<Eigen::Index>(samples.size());
  Eigen::Matrix<double, Eigen::Dynamic, kRegressors> Phi(S, kRegressors);
  Eigen::VectorXd w_r(S), prior(S);
  for (Eigen::Index i = 0; i < S; ++i) {
    Phi.row(i) = regressors(samples[std::size_t(i)], r).transpose();
    w_r(i) = samples[std::size_t(i)].w / r;
    prior(i) = samples[std::size_t(i)].weight;
  }
  Eigen::VectorXd omega = prior;
  HeightFit fit;
  Eigen::LDLT<Normal> ldlt;
  double total = 0.0;
  for (int pass = 0; pass <= config.robust_iterations; ++pass) {
    const Eigen::Matrix<double, Eigen::Dynamic, kRegressors> weighted = omega.asDiagonal() * Phi;
    Normal M = Phi.transpose() * weighted;
    const Regressors rhs = weighted.transpose() * w_r;
    total = omega.sum();
    M.diagonal().array() += kRidge * total;
    ldlt.compute(M);
    fit.theta = ldlt.solve(rhs);
    const Eigen::VectorXd residual = r * (w_r - Phi * fit.theta);
    for (Eigen::Index i = 0; i < S; ++i) omega(i) = prior(i) * huberWeight(residual(i), config.robust_threshold_m);
  }
  // [M⁻¹]_σσ of the scaled regressor z/r is r² times that of z: E = r sqrt(Σω / [M_scaled⁻¹]_σσ).
  const double inverse_sigma = ldlt.solve(Regressors::Unit(kSigma))(kSigma);
  fit.excitation_m = inverse_sigma > 0.0 ? r * std::sqrt(total / inverse_sigma) : 0.0;
  fit.finite = fit.theta.allFinite() && std::isfinite(fit.excitation_m);
  return fit;
}

/** (1) at point \p n of \p frame, whose contour has orientation \p orientation. */
LocalFrame localFrame(const std::vector<Eigen::Vector3d>& wP, const Eigen::Vector3d& wZp, std::size_t n,
                      double orientation) {
  const std::size_t N = wP.size();
  LocalFrame f;
  f.origin = wP[n];
  const Eigen::Vector3d chord = wP[(n + 1) % N] - wP[(n + N - 1) % N];
  const double length = chord.norm();
  if (!(length > kCoincident)) return f;
  f.e_z = wZp;
  f.e_t = chord / length;
  // e_t turned by −90° about e_z: (ty, −tx) in the probe plane, outward for a positive area.
  f.e_m = orientation * f.e_t.cross(wZp);
  f.valid = true;
  return f;
}

/** Appends to \p samples the points j−k..j+k of \p points (2) inside the kernel's support,
 *  weighted by the kernel κ times \p weight. */
void addSamples(const std::vector<Eigen::Vector3d>& points, std::size_t j, const LocalFrame& f,
                const OnlineModelConfig& config, double weight, std::vector<Sample>& samples) {
  const long N = static_cast<long>(points.size());
  for (long d = -config.neighbours; d <= config.neighbours; ++d) {
    const Eigen::Vector3d q = points[static_cast<std::size_t>(((static_cast<long>(j) + d) % N + N) % N)] - f.origin;
    const double d2 = q.squaredNorm() / (config.neighbourhood_radius_m * config.neighbourhood_radius_m);
    if (d2 >= 1.0) continue;
    samples.push_back({f.e_t.dot(q), f.e_m.dot(q), f.e_z.dot(q), weight * (1.0 - d2) * (1.0 - d2)});
  }
}

void require(bool condition, const std::string& field, const std::string& expected) {
  if (!condition) throw std::invalid_argument("OnlineModelConfig." + field + ": expected " + expected);
}

}  // namespace

void validate(const OnlineModelConfig& c) {
  require(c.forgetting_factor > 0.0 && c.forgetting_factor <= 1.0, "forgetting_factor", "a value in (0, 1]");
  require(c.max_keyframes >= 1, "max_keyframes", "at least 1");
  require(c.neighbours >= 1, "neighbours", "at least 1");
  require(c.neighbourhood_radius_m > 0.0 && std::isfinite(c.neighbourhood_radius_m), "neighbourhood_radius_m",
          "a finite length > 0");
  require(c.keyframe_motion_m > 0.0 && std::isfinite(c.keyframe_motion_m), "keyframe_motion_m", "a finite length > 0");
  require(c.min_excitation_m > 0.0 && std::isfinite(c.min_excitation_m), "min_excitation_m", "a finite length > 0");
  require(c.robust_threshold_m > 0.0, "robust_threshold_m", "a length > 0 (infinity: plain least squares)");
  require(c.robust_iterations >= 0, "robust_iterations", "at least 0");
  require(c.slope_smoothing >= 0.0 && std::isfinite(c.slope_smoothing), "slope_smoothing",
          "a finite number of samples >= 0 (0: none)");
}

OnlineNormalModel::OnlineNormalModel(const OnlineModelConfig& config) : config_(config) { validate(config_); }

void OnlineNormalModel::reset() {
  keyframes_.clear();
  estimates_.clear();
}

bool OnlineNormalModel::isKeyframe(const Frame& frame) const {
  if (keyframes_.empty()) return true;
  const Frame& last = keyframes_.front();
  double sum2 = 0.0;
  for (const Eigen::Vector3d& p : frame.wP) {
    const double elevation = last.wZp.dot(p - last.wtp);
    sum2 += elevation * elevation;
  }
  return std::sqrt(sum2 / static_cast<double>(frame.wP.size())) >= config_.keyframe_motion_m;
}

void OnlineNormalModel::update(const std::vector<Eigen::Vector2d>& contour_xy, const vpHomogeneousMatrix& wMp) {
  const std::size_t N = contour_xy.size();
  if (N < static_cast<std::size_t>(2 * config_.neighbours + 1))
    throw std::invalid_argument(
        "OnlineNormalModel::update: expected at least 2k + 1 = " + std::to_string(2 * config_.neighbours + 1) +
        " contour points, got " + std::to_string(N));
  for (const Eigen::Vector2d& p : contour_xy)
    if (!p.allFinite()) throw std::invalid_argument("OnlineNormalModel::update: a contour point is not finite");
  if (!keyframes_.empty() && keyframes_.front().wP.size() != N) reset();

  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  Frame frame;
  frame.wZp = wRp.col(2);
  frame.wtp = toEigen(wMp.getTranslationVector());
  frame.wP.reserve(N);
  for (const Eigen::Vector2d& p : contour_xy) frame.wP.push_back(frame.wtp + wRp.leftCols<2>() * p);

  const bool keyframe = isKeyframe(frame);
  if (keyframe) {
    keyframes_.push_front(frame);
    if (keyframes_.size() > static_cast<std::size_t>(config_.max_keyframes)) keyframes_.pop_back();
  }
  const double orientation = signedArea(contour_xy) < 0.0 ? -1.0 : 1.0;
  estimates_.resize(N);
  for (std::size_t n = 0; n < N; ++n) estimates_[n] = estimate(frame, n, orientation, keyframe);
  if (config_.slope_smoothing > 0.0) smoothSlopes();
}

void OnlineNormalModel::smoothSlopes() {
  const long N = static_cast<long>(estimates_.size());
  const double s = config_.slope_smoothing;
  const long half = std::min<long>((N - 1) / 2, static_cast<long>(std::ceil(3.0 * s)));
  std::vector<double> smoothed(estimates_.size(), 0.0);
  for (long n = 0; n < N; ++n) {
    double sum = 0.0, total = 0.0;
    for (long d = -half; d <= half; ++d) {
      const Estimate& e = estimates_[static_cast<std::size_t>(((n + d) % N + N) % N)];
      if (!e.converged) continue;
      const double g = std::exp(-0.5 * double(d * d) / (s * s));
      sum += g * e.sigma;
      total += g;
    }
    smoothed[std::size_t(n)] = total > 0.0 ? sum / total : 0.0;
  }
  for (std::size_t n = 0; n < estimates_.size(); ++n) {
    Estimate& e = estimates_[n];
    if (!e.converged) continue;
    e.setSlope(smoothed[n]);
  }
}

OnlineNormalModel::Estimate OnlineNormalModel::estimate(const Frame& current, std::size_t n, double orientation,
                                                        bool current_is_keyframe) const {
  Estimate e;
  const LocalFrame f = localFrame(current.wP, current.wZp, n, orientation);
  if (!f.valid) return e;
  e.wN = f.e_m;  // the fallback (7) until the fit is excited enough

  std::vector<Sample> samples;
  samples.reserve(static_cast<std::size_t>((2 * config_.neighbours + 1) * (config_.max_keyframes + 1)));
  addSamples(current.wP, n, f, config_, 1.0, samples);
  double weight = 1.0;
  for (std::size_t i = current_is_keyframe ? 1 : 0; i < keyframes_.size(); ++i) {
    weight *= config_.forgetting_factor;
    const std::vector<Eigen::Vector3d>& points = keyframes_[i].wP;
    addSamples(points, nearestIndex(points, f.origin), f, config_, weight, samples);
  }

  const HeightFit fit = fitHeight(samples, config_);
  if (!fit.finite) return e;
  e.excitation_m = fit.excitation_m;
  if (fit.excitation_m < config_.min_excitation_m) return e;
  e.in_plane = f.e_m - fit.theta(kA1) * f.e_t;
  e.e_z = f.e_z;
  e.setSlope(fit.theta(kSigma));
  e.converged = true;
  return e;
}

Eigen::Vector3d OnlineNormalModel::normal(const Eigen::Vector3d& /*wP*/, std::size_t index) const {
  return index < estimates_.size() ? estimates_[index].wN : Eigen::Vector3d::Zero();
}

bool OnlineNormalModel::converged(std::size_t index) const {
  return index < estimates_.size() && estimates_[index].converged;
}

std::size_t OnlineNormalModel::fallbackCount() const {
  return static_cast<std::size_t>(
      std::count_if(estimates_.begin(), estimates_.end(), [](const Estimate& e) { return !e.converged; }));
}

double OnlineNormalModel::excitation(std::size_t index) const {
  return index < estimates_.size() ? estimates_[index].excitation_m : 0.0;
}

double meanAngleError(const SurfaceNormalModel& estimate, const SurfaceNormalModel& reference,
                      const std::vector<Eigen::Vector2d>& contour_xy, const vpHomogeneousMatrix& wMp) {
  if (contour_xy.empty()) return 0.0;
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d wtp = toEigen(wMp.getTranslationVector());
  double sum = 0.0;
  for (std::size_t k = 0; k < contour_xy.size(); ++k) {
    const Eigen::Vector3d wP = wtp + wRp.leftCols<2>() * contour_xy[k];
    const Eigen::Vector3d a = estimate.normal(wP, k), b = reference.normal(wP, k);
    const double norms = a.norm() * b.norm();
    sum += norms > 0.0 ? std::acos(std::min(1.0, std::abs(a.dot(b)) / norms)) : M_PI / 2;
  }
  return sum / static_cast<double>(contour_xy.size());
}

}  // namespace usvs
