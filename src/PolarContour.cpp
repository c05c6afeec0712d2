#include "usvs/PolarContour.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>

#include "Bilinear.h"
#include "usvs/Error.h"

namespace usvs {
namespace {

/** The force is linear in J up to kOutlierClamp·w: clamping it near ±w would cut the bright
 *  speckle's long tail on one side of the boundary only and bias the edge towards it. */
constexpr double kOutlierClamp = 8.0;

/** \p config, when samples ≥ 4·harmonics (the exact quadratures of FourierCurve). */
const ContourParameters& checkedSamples(const ContourParameters& config) {
  if (config.samples < 4 * config.harmonics)
    throw InputError("contour.samples", "at least 4 × contour.harmonics = " + std::to_string(4 * config.harmonics),
                     std::to_string(config.samples));
  return config;
}

/** Whether (\p u, \p v) [px] lies on the image (within half a pixel of its outer pixels'
 *  centres) and in its scan region. */
bool inImageAndScan(const IntensityMaps& maps, double u, double v) {
  const ImageGeometry& g = maps.smoothed.geometry;
  return u >= -0.5 && v >= -0.5 && u <= g.width - 0.5 && v <= g.height - 0.5 && inScan(maps.scan, u, v);
}

/** Mean of J over \p rings equal-area radial samples of [r0, r1] along the ray from \p c in
 *  the direction (\p cu, \p su), of those in the image and its scan region; none: NaN. */
double annulusMean(const IntensityMaps& maps, const Eigen::Vector2d& c, double cu, double su, double r0, double r1,
                   int rings) {
  double s = 0;
  int in_scan = 0;
  for (int m = 0; m < rings; ++m) {
    const double rm = std::sqrt(r0 * r0 + (m + 0.5) / rings * (r1 * r1 - r0 * r0));
    const double u = c.x() + rm * cu, v = c.y() + rm * su;
    if (!inImageAndScan(maps, u, v)) continue;
    s += maps.smoothed.at(u, v);
    ++in_scan;
  }
  return in_scan > 0 ? s / in_scan : std::numeric_limits<double>::quiet_NaN();
}

/** Replaces the NaN of \p x (samples whose band lies outside the scan) by the mean of the
 *  others; all NaN: zero. */
void fillOutsideScan(Eigen::VectorXd& x) {
  double sum = 0;
  int n = 0;
  for (double v : x)
    if (!std::isnan(v)) sum += v, ++n;
  const double mean = n > 0 ? sum / n : 0.0;
  for (double& v : x)
    if (std::isnan(v)) v = mean;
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
    : config_(checkedSamples(config)),
      curve_(config.harmonics, config.samples),
      edge_fit_(config.edge_fit, config.harmonics, config.samples),
      local_means_(config.samples, config.mean_harmonics),
      capture_means_(config.samples, std::min(config.capture_mean_harmonics, config.mean_harmonics)) {
  const int h = config.harmonics, n = config.samples, dim = 2 * h + 1;
  const double sigma_psf = config.psf_sigma_px, sigma_s = config.smoothing_px;
  blur_variance_ = sigma_psf * sigma_psf + sigma_s * sigma_s;
  // C_j = ∫φ_j², K_j from E_int and the area term (eqs. 5–6; see the header).
  const double a = config.length_weight, b = config.curvature_weight, l = config.area_weight;
  c_over_tau_.resize(dim);
  lhs_.resize(dim);
  c_over_tau_(0) = 2 * M_PI / config.step;
  lhs_(0) = c_over_tau_(0) + 2 * M_PI * (a + b + l);
  for (int k = 1; k <= h; ++k) {
    const double k2 = double(k) * k;
    const double K = M_PI * (a * (1 + k2) + b * ((k2 + 1) * (k2 + 1) + 4 * k2) + l);
    c_over_tau_(k) = c_over_tau_(k + h) = M_PI / config.step;
    lhs_(k) = lhs_(k + h) = M_PI / config.step + K;
  }
  for (Eigen::VectorXd* v :
       {&work_.rho, &work_.drho, &work_.ddrho, &work_.offset, &work_.force, &work_.cin, &work_.cout})
    v->resize(n);
  work_.Q.resize(dim);
}

PolarContour::MeanFit::MeanFit(int samples, int order)
    : basis(fourierBasis(samples, std::min(order, (samples - 1) / 2), false)),
      projection((basis.transpose() * basis).ldlt().solve(basis.transpose())) {}

void PolarContour::sampleRho(Workspace& work) const { work.rho.noalias() = curve_.basis() * curve_.q(); }

void PolarContour::regionMeans(const IntensityMaps& maps, Means means, Workspace& work) const {
  // The means skip a gap of 2σ + 1 px on each side of the curve: the blurred transition
  // would pull both means towards each other, and the half-way level off the boundary.
  const double gap = 2 * config_.smoothing_px + 1;
  const double band =
      means == Means::capture ? std::max(config_.band_px, config_.capture_band_ratio * curve_.q()(0)) : config_.band_px;
  const Eigen::MatrixXd& basis = curve_.basis();
  const Eigen::Vector2d& c = curve_.centre();
  const int h = curve_.harmonics();
  double sum_in = 0, w_in = 0;
  for (int n = 0; n < curve_.samples(); ++n) {
    const double cu = basis(n, 1), su = basis(n, h + 1);
    const double r_in1 = std::max(work.rho(n) - gap, 0.0);
    const double r_in0 = means == Means::capture ? 0.0 : std::max(r_in1 - band, 0.0);
    const double r_out0 = std::max(work.rho(n), 0.0) + gap, r_out1 = r_out0 + band;
    work.cin(n) = annulusMean(maps, c, cu, su, r_in0, r_in1, means == Means::capture ? kInteriorRings : kBandRings);
    work.cout(n) = annulusMean(maps, c, cu, su, r_out0, r_out1, kBandRings);
    if (std::isnan(work.cin(n))) continue;
    const double a_in = r_in1 * r_in1 - r_in0 * r_in0;
    sum_in += a_in * work.cin(n);
    w_in += a_in;
  }
  fillOutsideScan(work.cin);
  fillOutsideScan(work.cout);
  if (means == Means::capture) {
    work.cin.setConstant(w_in > 0 ? sum_in / w_in : 0.0);
    capture_means_.apply(work.cout);
  } else {
    local_means_.apply(work.cin);
    local_means_.apply(work.cout);
  }
}

double PolarContour::polarity(double c_in, double c_out) const {
  if (config_.contrast == ContrastKind::dark) return -1.0;
  if (config_.contrast == ContrastKind::bright) return 1.0;
  return c_in >= c_out ? 1.0 : -1.0;
}

void PolarContour::halfLevelOffsets(Workspace& work) const {
  // b = ½σ_b²κ / cos γ, κ = (ρ² + 2ρ'² − ρρ'')/(ρ² + ρ'²)^(3/2), cos γ = ρ/(ρ² + ρ'²)^(1/2).
  const double sigma_b = std::sqrt(blur_variance_);
  work.drho.noalias() = curve_.basisD() * curve_.q();
  work.ddrho.noalias() = curve_.basisDD() * curve_.q();
  for (int n = 0; n < curve_.samples(); ++n) {
    const double r = work.rho(n), dr = work.drho(n), speed2 = r * r + dr * dr;
    const double b = r > 0 ? 0.5 * blur_variance_ * (speed2 + dr * dr - r * work.ddrho(n)) / (r * speed2) : 0.0;
    work.offset(n) = std::clamp(b, -sigma_b, sigma_b);
  }
}

void PolarContour::regionForce(const IntensityMaps& maps, Workspace& work) const {
  const SmoothedMap& J = maps.smoothed;
  const double s = polarity(work.cin.mean(), work.cout.mean()), contrast = s * (work.cin.mean() - work.cout.mean());
  const double w = config_.region_weight_px;
  const Eigen::MatrixXd& basis = curve_.basis();
  const Eigen::Vector2d& c = curve_.centre();
  const int h = curve_.harmonics();
  for (int n = 0; n < curve_.samples(); ++n) {
    const double r = work.rho(n) - work.offset(n);
    const double u = c.x() + r * basis(n, 1), v = c.y() + r * basis(n, h + 1);
    const bool in_image = inImageAndScan(maps, u, v);
    const double delta = std::max(s * (work.cin(n) - work.cout(n)), 0.5 * contrast);
    const double F = in_image ? w * s * (J.at(u, v) - 0.5 * (work.cin(n) + work.cout(n))) / delta : -w;
    work.force(n) = contrast > 0 ? std::clamp(F, -kOutlierClamp * w, kOutlierClamp * w) : 0.0;
  }
}

void PolarContour::projectForce(Means means, Workspace& work) const {
  const int h = curve_.harmonics();
  work.Q.noalias() = curve_.basis().transpose() * work.force;
  work.Q *= 2 * M_PI / curve_.samples();
  if (means == Means::capture) {
    // Capture: only the first harmonics move, the curve cannot catch on speckle.
    const int hc = std::min(config_.capture_harmonics, h);
    work.Q.segment(1 + hc, h - hc).setZero();
    work.Q.tail(h - hc).setZero();
  }
}

double PolarContour::semiImplicitStep(const Eigen::VectorXd& Q) {
  const Eigen::VectorXd& q = curve_.q();
  const Eigen::VectorXd q_next = (c_over_tau_.cwiseProduct(q) + Q).cwiseQuotient(lhs_);
  Eigen::VectorXd dq = q_next - q;
  // The step is limited to an RMS radial motion of w, after the projection, so that the
  // force stays linear in J.
  const double w = config_.region_weight_px, rms = FourierCurve::rmsRadial(dq);
  if (rms > w) dq *= w / rms;
  curve_.displace(dq);
  return std::min(rms, w);
}

cv::Rect PolarContour::reachOf(const Eigen::VectorXd& rho, double margin_px) const {
  // The bands end gap + band outside the curve; the erf edge fit reads P up to 2σ_e + one
  // step of its samples either side of curves it moves by up to 1 px RMS per iteration (the
  // rank fit reads only the grey levels, which cover the frame); bilinear reads a pixel further.
  const double gap = 2 * config_.smoothing_px + 1;
  const double edge = config_.edge_fit.profile == EdgeProfile::rank
                          ? 0.0
                          : 2 * config_.edge_fit.sigma_px + config_.edge_fit.step_px + config_.edge_fit.iterations;
  const double out = std::max(gap + config_.band_px, edge) + 2 + margin_px;
  const Eigen::MatrixXd& basis = curve_.basis();
  const Eigen::Vector2d& c = curve_.centre();
  const int h = curve_.harmonics();
  double u0 = c.x(), u1 = c.x(), v0 = c.y(), v1 = c.y();
  for (int n = 0; n < curve_.samples(); ++n) {
    const double r = std::max(rho(n), 0.0) + out;
    const double u = c.x() + r * basis(n, 1), v = c.y() + r * basis(n, h + 1);
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const int x0 = int(std::floor(u0)), y0 = int(std::floor(v0));
  return cv::Rect(x0, y0, int(std::ceil(u1)) - x0 + 1, int(std::ceil(v1)) - y0 + 1);
}

cv::Rect PolarContour::reach(double margin_px) const {
  Eigen::VectorXd rho = curve_.basis() * curve_.q();
  return reachOf(rho, margin_px);
}

double PolarContour::step(const IntensityMaps& maps, Means means) {
  sampleRho(work_);
  if (!maps.covers(reachOf(work_.rho, 0))) work_.left_region = true;
  halfLevelOffsets(work_);
  regionMeans(maps, means, work_);
  regionForce(maps, work_);
  projectForce(means, work_);
  return semiImplicitStep(work_.Q);
}

double PolarContour::edgeSupport(const IntensityMaps& maps, double polarity, const Workspace& work) const {
  const SmoothedMap& J = maps.smoothed;
  const double half = 0.5 * config_.band_px;
  const Eigen::MatrixXd& basis = curve_.basis();
  const Eigen::Vector2d& c = curve_.centre();
  const int h = curve_.harmonics(), N = curve_.samples();
  int support = 0;
  for (int n = 0; n < N; ++n) {
    const double cu = basis(n, 1), su = basis(n, h + 1);
    const double r_in = std::max(work.rho(n) - half, 0.0), r_out = work.rho(n) + half;
    const double j_in = J.at(c.x() + r_in * cu, c.y() + r_in * su);
    const double j_out = J.at(c.x() + r_out * cu, c.y() + r_out * su);
    support += polarity * (j_in - j_out) > 0;
  }
  return double(support) / N;
}

ContourReport PolarContour::check(const IntensityMaps& maps, int iterations, bool moving, Workspace& work) const {
  const ImageGeometry& g = maps.smoothed.geometry;
  ContourReport r;
  r.iterations = iterations;
  sampleRho(work);
  r.outside_region = work.left_region || !maps.covers(reachOf(work.rho, 0));
  regionMeans(maps, Means::capture, work);
  const double c_in = work.cin(0), c_out = work.cout.mean();
  r.contrast_db = contrastDb(config_, c_in, c_out);
  r.edge_support = edgeSupport(maps, polarity(c_in, c_out), work);
  std::ostringstream msg;
  msg.precision(3);
  const double mean_rho = curve_.q()(0), min_rho = work.rho.minCoeff();
  // A sample within 1 px of the border: the object is cut by it (the force keeps the curve in).
  // A sample outside the scan region: the object is cut by the scan's edge.
  int outside = 0, outside_scan = 0;
  for (const Eigen::Vector2d& p : curve_.pointsPx()) {
    outside += g.borderDistance(p) < 0.5;
    outside_scan += !inScan(maps.scan, p.x(), p.y());
  }
  const bool wrong_polarity = (config_.contrast == ContrastKind::dark && r.contrast_db > 0) ||
                              (config_.contrast == ContrastKind::bright && r.contrast_db < 0);
  if (mean_rho < config_.min_radius_px) {
    r.status = ContourStatus::collapsed;
    msg << "contour collapsed: mean radius " << mean_rho << " px (minimum " << config_.min_radius_px << " px)";
  } else if (outside > 0) {
    r.status = ContourStatus::left_image;
    msg << outside << " of " << curve_.samples() << " contour samples lie on or outside the border of the " << g.width
        << "x" << g.height << " image";
  } else if (outside_scan > 0) {
    r.status = ContourStatus::left_image;
    msg << outside_scan << " of " << curve_.samples() << " contour samples lie outside the scan region of the image";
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

int PolarContour::evolve(const IntensityMaps& maps, Means means, double tolerance_px, bool& moving) {
  int it = 0;
  moving = true;
  while (moving && it < config_.max_iterations && curve_.q()(0) >= config_.min_radius_px) {
    moving = step(maps, means) >= tolerance_px;
    ++it;
  }
  return it;
}

void PolarContour::fitEdge(const IntensityMaps& maps) {
  // The local means of the converged curve: the fit moves it by a fraction of a pixel, far
  // less than the gap of the bands from the curve.
  sampleRho(work_);
  regionMeans(maps, Means::local, work_);
  edge_fit_.fit(maps, work_.cin, work_.cout, curve_);
}

ContourReport PolarContour::converge(const IntensityMaps& maps) {
  bool moving = true;
  const int it = evolve(maps, Means::local, config_.tolerance_px, moving);
  keepSnake();
  if (!moving) fitEdge(maps);
  return check(maps, it, moving, work_);
}

ContourReport PolarContour::segment(const IntensityMaps& maps) {
  work_.left_region = false;
  bool moving = true;
  const int capture = evolve(maps, Means::capture, config_.capture_tolerance_px, moving);
  ContourReport r = recentreAndConverge(maps);
  r.iterations += capture;
  return r;
}

ContourReport PolarContour::track(const IntensityMaps& maps) {
  work_.left_region = false;
  curve_.set(snake_.centre_px, snake_.q);
  return recentreAndConverge(maps);
}

ContourReport PolarContour::recentreAndConverge(const IntensityMaps& maps) {
  if (!curve_.recentre()) {
    ContourReport r;
    r.status = ContourStatus::not_star_shaped;
    r.message = "the contour crosses its own centre (ρ ≤ 0 somewhere): it cannot be re-centred";
    return r;
  }
  return converge(maps);
}

}  // namespace usvs
