// The polar Fourier active contour: accuracy against the true section on
// simulated B-scans of three shapes and both contrasts, from a near and a far initial
// circle, over a tracked sequence, and its failure detection.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <tuple>

#include "scenes.h"
#include "usvs/ContourInitialisation.h"
#include "usvs/Error.h"
#include "usvs/GroundTruth.h"
#include "usvs/PolarContour.h"
#include "usvs/Preprocessing.h"
#include "usvs/Simulator.h"
#include "usvs/SpeckleSimulator.h"

#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>

using namespace usvs;
using usvs::test::noisyDisc;

namespace {

constexpr double kDeg = M_PI / 180.0;

using test::Scene;

/** The scene \p name: "egg" (config/egg_simulation.yaml), "ellipsoid"
 *  (config/ellipsoid_exact.yaml), dark in speckled tissue; "heart" (config/heart_exvivo.yaml),
 *  lobed, bright tissue in anechoic water. */
Scene& scene(const std::string& name) {
  static const std::map<std::string, std::string> files{
      {"egg", "egg_simulation.yaml"}, {"ellipsoid", "ellipsoid_exact.yaml"}, {"heart", "heart_exvivo.yaml"}};
  return test::sceneOfConfig(files.at(name));
}

/** probe.desired moved in the probe frame by \p dt [m] and rotated by the θu vector \p dr [rad]. */
Pose moved(const Config& config, const Eigen::Vector3d& dt, const Eigen::Vector3d& dr) {
  const vpHomogeneousMatrix delta(vpTranslationVector(dt.x(), dt.y(), dt.z()), vpThetaUVector(dr.x(), dr.y(), dr.z()));
  return Pose::fromMatrix(config.probe.desired.matrix() * delta);
}

/** A pose near probe.desired: ±2 mm lateral, ±1.5 mm depth, ±2 mm elevation, ±4° tilts,
 *  ±10° in-plane rotation (probe frame). */
Pose randomPose(const Config& config, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  return moved(config, Eigen::Vector3d(2e-3 * U(rng), 1.5e-3 * U(rng), 2e-3 * U(rng)),
               Eigen::Vector3d(4 * kDeg * U(rng), 4 * kDeg * U(rng), 10 * kDeg * U(rng)));
}

/** Whether the whole true section at \p p lies inside the image: no coverage on the
 *  4 px wide border. */
bool insideImage(const Scene& s, const Pose& p) {
  const TrueSection t = trueSection(*s.simulator->object(), p.matrix(), s.config.image);
  if (!t.cuts) return false;
  const cv::Mat1f& c = t.coverage.pixels;
  const cv::Rect inner(4, 4, c.cols - 8, c.rows - 8);
  return cv::sum(c)[0] - cv::sum(c(inner))[0] == 0.0 && cv::sum(c)[0] > 0;
}

/** A random pose whose section lies inside the image. */
Pose randomPoseInside(const Scene& s, std::mt19937& rng) {
  Pose p = randomPose(s.config, rng);
  while (!insideImage(s, p)) p = randomPose(s.config, rng);
  return p;
}

std::string describe(const Pose& p) {
  std::ostringstream os;
  os.precision(4);
  os << "pose (mm, deg) " << p.t_m.x() * 1e3 << "," << p.t_m.y() * 1e3 << "," << p.t_m.z() * 1e3 << ","
     << p.thetau_rad.x() / kDeg << "," << p.thetau_rad.y() / kDeg << "," << p.thetau_rad.z() / kDeg;
  return os.str();
}

/** Errors of a contour against the true section. */
struct Accuracy {
  double dice = 0, area_rel = 0, centroid_px = 0, mean_distance_px = 0;
  double area_signed = 0;                 ///< (a − a_true)/a_true
  Eigen::Vector2d centroid_signed{0, 0};  ///< centroid − true centroid [px]
  std::string text() const {
    std::ostringstream os;
    os << "Dice " << dice << ", area error " << 100 * area_rel << " % (signed " << 100 * area_signed
       << " %), centroid error " << centroid_px << " px (" << centroid_signed.transpose() << "), mean radial distance "
       << mean_distance_px << " px";
    return os.str();
  }
};

/** Distance along each contour ray from the sample to the true surface, by bisection on
 *  the object's implicit function (an upper bound of the normal distance) [px]. */
double meanRadialDistance(const PolarContour& contour, const ObjectShape& object, const vpHomogeneousMatrix& wMp,
                          const ImageGeometry& g) {
  auto inside = [&](const Eigen::Vector2d& uv) {
    return object.contains(transformPoint(wMp, Eigen::Vector3d(g.x(uv.x()), g.y(uv.y()), 0)));
  };
  const std::vector<Eigen::Vector2d> p = contour.pointsPx();
  double sum = 0;
  for (std::size_t n = 0; n < p.size(); ++n) {
    const Eigen::Vector2d e = (p[n] - contour.centre()).normalized();
    const bool start_inside = inside(p[n]);
    double a = 0, b = 0;
    for (double t = 0.25; t < 40; t += 0.25) {
      const double s = start_inside ? t : -t;
      if (inside(p[n] + s * e) != start_inside) {
        a = s - (start_inside ? 0.25 : -0.25);
        b = s;
        break;
      }
    }
    if (a == b) return INFINITY;
    for (int i = 0; i < 30; ++i) {
      const double m = 0.5 * (a + b);
      (inside(p[n] + m * e) == start_inside ? a : b) = m;
    }
    sum += std::abs(0.5 * (a + b));
  }
  return sum / p.size();
}

Accuracy accuracy(const PolarContour& contour, const Scene& s, const vpHomogeneousMatrix& wMp) {
  const ImageGeometry& g = s.config.image;
  const TrueSection truth = trueSection(*s.simulator->object(), wMp, g);
  Accuracy a;
  a.dice = dice(contour.coverage(g), truth.coverage);
  const Features f = Features::of(contour.momentsProbe(g));
  a.area_signed = (f.a - truth.features.a) / truth.features.a;
  a.area_rel = std::abs(a.area_signed);
  a.centroid_signed = Eigen::Vector2d(f.xg - truth.features.xg, f.yg - truth.features.yg) / g.pixel_m;
  a.centroid_px = a.centroid_signed.norm();
  a.mean_distance_px = meanRadialDistance(contour, *s.simulator->object(), wMp, g);
  return a;
}

/** Required accuracy: Dice at least, the others at most (area as a fraction). */
struct Bounds {
  double dice, distance_px, area, centroid_px;
};

/** The accuracy targets (docs/accuracy.md). */
constexpr Bounds kTargets{0.97, 1.0, 0.02, 0.5};

/** Where a scene does not meet kTargets, the floor measured (worst case + ~10 %, seed-fixed),
 *  so that a regression fails; the report says which targets are met. The measurements, and
 *  what the B-scans allow (the known-shape bound): docs/accuracy.md. */
constexpr Bounds kEllipsoidTrackingFloor{0.97, 1.0, 0.02, 0.62};
constexpr Bounds kEggFarFloor{0.97, 1.0, 0.02, 0.57};
constexpr Bounds kEggTrackingFloor{0.97, 1.0, 0.02, 0.75};
constexpr Bounds kHeartColdFloor{0.97, 1.0, 0.04, 0.9};
constexpr Bounds kHeartTrackingFloor{0.95, 1.2, 0.056, 0.95};

/** The worst value of each error over a run, with where it happened; printed with the
 *  targets, then asserted against the required bounds. */
class Worst {
 public:
  explicit Worst(std::string title) : title_(std::move(title)) {}
  void add(const Accuracy& a, const std::string& context) {
    ++count_;
    keep(a.dice, -1, dice_, a, context);
    keep(a.mean_distance_px, 1, distance_, a, context);
    keep(a.area_rel, 1, area_, a, context);
    keep(a.centroid_px, 1, centroid_, a, context);
  }
  void fail(const std::string& what) { failures_.push_back(what); }
  /** Prints the worst cases and whether kTargets are met, then expects \p required. */
  void report(const Bounds& required = kTargets) const {
    std::cout << title_ << ", worst over " << count_ << " results:\n";
    const bool met[4] = {dice_.value >= kTargets.dice, distance_.value <= kTargets.distance_px,
                         area_.value <= kTargets.area, centroid_.value <= kTargets.centroid_px};
    const Case* cases[4] = {&dice_, &distance_, &area_, &centroid_};
    for (int i = 0; i < 4; ++i)
      std::cout << "  " << cases[i]->name << " " << cases[i]->value << (met[i] ? "" : "  (target NOT met)") << " at "
                << cases[i]->context << "\n    " << cases[i]->accuracy.text() << "\n";
    for (const std::string& f : failures_) std::cout << "  FAILED " << f << "\n";
    std::cout << std::flush;
    EXPECT_TRUE(failures_.empty()) << failures_.size() << " segmentations failed, first: " << failures_.front();
    EXPECT_GE(dice_.value, required.dice) << dice_.context;
    EXPECT_LE(distance_.value, required.distance_px) << distance_.context;
    EXPECT_LE(area_.value, required.area) << area_.context;
    EXPECT_LE(centroid_.value, required.centroid_px) << centroid_.context;
  }

 private:
  struct Case {
    const char* name;
    double value;
    Accuracy accuracy;
    std::string context;
  };
  static void keep(double value, int sign, Case& worst, const Accuracy& a, const std::string& context) {
    if (worst.context.empty() || sign * value > sign * worst.value) worst = Case{worst.name, value, a, context};
  }
  std::string title_;
  int count_ = 0;
  Case dice_{"Dice", 1, {}, ""}, distance_{"mean distance [px]", 0, {}, ""}, area_{"area error", 0, {}, ""},
      centroid_{"centroid error [px]", 0, {}, ""};
  std::vector<std::string> failures_;
};

/** The true section's centroid [px] and equivalent radius √(a/π) [px]. */
Circle trueCircle(const Scene& s, const vpHomogeneousMatrix& wMp) {
  const ImageGeometry& g = s.config.image;
  const TrueSection truth = trueSection(*s.simulator->object(), wMp, g);
  return Circle{{g.u(truth.features.xg), g.v(truth.features.yg)}, std::sqrt(truth.features.a / M_PI) / g.pixel_m};
}

constexpr int kPoses = 20;

/** The paper's Fig. 2a: a circle 1.5–2× the object's equivalent radius, its centre offset
 *  by 20 % of that radius in a random direction. */
Circle farCircle(const Scene& s, const Pose& pose, std::mt19937& rng) {
  const Circle t = trueCircle(s, pose.matrix());
  std::uniform_real_distribution<double> scale(1.5, 2.0), angle(0, 2 * M_PI);
  const double phi = angle(rng);
  return Circle{t.centre_px + 0.2 * t.radius_px * Eigen::Vector2d(std::cos(phi), std::sin(phi)),
                scale(rng) * t.radius_px};
}

void coldStartAtRandomPoses(const std::string& name, bool far_init, const Bounds& required = kTargets) {
  Scene& s = scene(name);
  Preprocessor pre(s.contour());
  PolarContour contour(s.contour());
  Worst worst(name + (far_init ? " from a far circle" : " from the automatic initial circle"));
  for (int seed = 1; seed <= kPoses; ++seed) {
    std::mt19937 rng(seed);
    const Pose pose = randomPoseInside(s, rng);
    const BScan image = s.simulator->slicer().acquire(pose.matrix());
    std::ostringstream context;
    context << name << " seed " << seed << " " << describe(pose);
    Circle init;
    if (far_init) {
      init = farCircle(s, pose, rng);
    } else {
      std::string why;
      const auto found = automaticInitialCircle(image, s.contour(), &why);
      if (!found) {
        worst.fail(context.str() + ": no initial circle: " + why);
        continue;
      }
      init = *found;
    }
    context << ", initial circle " << init.centre_px.transpose() << " r " << init.radius_px;
    contour.initCircle(init.centre_px, init.radius_px);
    const ContourReport report = contour.segment(pre.intensity(image));
    if (!report.ok()) {
      worst.fail(context.str() + ": " + toString(report.status) + ": " + report.message);
      continue;
    }
    worst.add(accuracy(contour, s, pose.matrix()), context.str() + ", " + std::to_string(report.iterations) + " steps");
  }
  worst.report(required);
}

/** The mean power image without speckle at \p pose, unsmoothed and smoothed as the
 *  Preprocessor smooths: what the speckled B-scans average to. The echogenicity
 *  map's section weighted over the slice thickness (the elevation |PSF|², by 5-point
 *  Gauss–Hermite quadrature of probe z), blurred in-plane by the lateral and axial |PSF|²
 *  (Gaussians of σ = FWHM/(2√(2 ln 2))/√2), attenuated along world depth by what the TGC
 *  leaves, in the units of the Preprocessor's power map (white = 1, the log compression's
 *  floor 10^(−D/10) below). */
IntensityMaps meanPowerImage(const Scene& s, const Pose& pose) {
  const ImageGeometry& g = s.config.image;
  const UltrasoundConfig& us = s.config.ultrasound;
  const double to_sigma = 1.0 / (2 * std::sqrt(2 * std::log(2.0))) / std::sqrt(2.0);
  const double sigma_z = us.elevation_fwhm_m * to_sigma;
  constexpr double kNodes[5] = {-2.0201828705, -0.9585724646, 0, 0.9585724646, 2.0201828705};
  constexpr double kWeights[5] = {0.0199532421, 0.3936193232, 0.9453087205, 0.3936193232, 0.0199532421};
  cv::Mat1f inside(g.height, g.width, 0.f);
  for (int i = 0; i < 5; ++i) {
    const vpHomogeneousMatrix dz(vpTranslationVector(0, 0, std::sqrt(2.0) * sigma_z * kNodes[i]),
                                 vpThetaUVector(0, 0, 0));
    inside += float(kWeights[i] / std::sqrt(M_PI)) *
              trueSection(*s.simulator->object(), pose.matrix() * dz, g, 8).coverage.pixels;
  }
  cv::GaussianBlur(inside, inside, cv::Size(), us.lateral_fwhm_m * to_sigma / g.pixel_m,
                   PointSpreadFunction::axialFwhm(us) * to_sigma / g.pixel_m, cv::BORDER_REPLICATE);
  const double white = us.display_top_db, floor = std::pow(10.0, -us.dynamic_range_db / 10);
  const double p_in = std::pow(10.0, (us.object_echogenicity_db - white) / 10);
  const double p_out = std::pow(10.0, (us.background_echogenicity_db - white) / 10);
  const double residual_db_per_m =
      (1 - us.tgc_compensation) * 2 * us.attenuation_db_cm_mhz * us.center_frequency_hz * 1e-6 * 100;
  FloatImage J(g);
  for (int v = 0; v < g.height; ++v)
    for (int u = 0; u < g.width; ++u) {
      const double depth = std::max(0.0, transformPoint(pose.matrix(), Eigen::Vector3d(g.x(u), g.y(v), 0)).y());
      const double p =
          (p_in * inside(v, u) + p_out * (1 - inside(v, u))) * std::pow(10.0, -residual_db_per_m * depth / 10);
      J.pixels(v, u) = float(std::max(p, floor));
    }
  const double sigma = s.contour().smoothing_px;
  IntensityMaps maps{J, SmoothedMap(g)};
  cv::GaussianBlur(J.pixels, maps.smoothed.pixels, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
  return maps;
}

/** The method's own error, without speckle: the contour on meanPowerImage() from the far
 *  circle, at the poses of coldStartAtRandomPoses(). */
void withoutSpeckleAtRandomPoses(const std::string& name, const Bounds& required) {
  Scene& s = scene(name);
  PolarContour contour(s.contour());
  Worst worst(name + " without speckle (mean power image), from a far circle");
  for (int seed = 1; seed <= kPoses; ++seed) {
    std::mt19937 rng(seed);
    const Pose pose = randomPoseInside(s, rng);
    const Circle init = farCircle(s, pose, rng);
    std::ostringstream context;
    context << name << " seed " << seed << " " << describe(pose) << ", initial circle " << init.centre_px.transpose()
            << " r " << init.radius_px;
    contour.initCircle(init.centre_px, init.radius_px);
    const ContourReport report = contour.segment(meanPowerImage(s, pose));
    if (!report.ok()) {
      worst.fail(context.str() + ": " + toString(report.status) + ": " + report.message);
      continue;
    }
    worst.add(accuracy(contour, s, pose.matrix()), context.str() + ", " + std::to_string(report.iterations) + " steps");
  }
  worst.report(required);
}

/** The known-shape bound: the speckle-free mean image \p M (meanPowerImage, unsmoothed),
 *  shifted by d [px] and scaled by s about the true centroid \p c, with a gain and an offset,
 *  fitted by least squares to the B-scan's power \p P on the pixels of \p band (within 8 px
 *  of the true boundary). An estimator that knew the section's shape and the imaging (PSF,
 *  slice thickness, attenuation) exactly, and had only its position and size to find from
 *  the same speckle, would be off by d in the centroid and by s² − 1 in the area.
 *  Weighting::speckle weights each pixel by 1/M² (fully developed speckle: the power's sd
 *  is its mean), a one-step maximum-likelihood fit: on the heart in water it draws most of
 *  its precision from the water pixels at the log compression's floor, i.e. from the
 *  outermost tail of the slice thickness's halo. */
enum class Weighting { uniform, speckle };

struct KnownShapeFit {
  Eigen::Vector2d d{0, 0};
  double s = 1;
};

KnownShapeFit knownShapeFit(const FloatImage& P, const FloatImage& M, const cv::Mat1b& band, const Eigen::Vector2d& c,
                            Weighting weighting) {
  std::vector<cv::Point> pixels;
  cv::findNonZero(band, pixels);
  std::vector<double> weight(pixels.size(), 1.0);
  if (weighting == Weighting::speckle)
    for (std::size_t i = 0; i < pixels.size(); ++i) weight[i] = 1.0 / std::pow(M.pixels(pixels[i].y, pixels[i].x), 2);
  // Weighted residual of p ≈ α + β m over the band: S_pp − [S_p S_mp] [[n S_m] [S_m S_mm]]⁻¹ [S_p S_mp]ᵀ
  // (n = Σ w, S_pm = Σ w p m, ...), m = M(c + (x − c − d)/s) by bilinear interpolation.
  auto residual = [&](const KnownShapeFit& f) {
    double n = 0, sm = 0, smm = 0, sp = 0, smp = 0, spp = 0;
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const cv::Point& x = pixels[i];
      const Eigen::Vector2d y = c + (Eigen::Vector2d(x.x, x.y) - c - f.d) / f.s;
      const int u0 = int(std::floor(y.x())), v0 = int(std::floor(y.y()));
      const double a = y.x() - u0, b = y.y() - v0;
      const double m = (1 - b) * ((1 - a) * M.pixels(v0, u0) + a * M.pixels(v0, u0 + 1)) +
                       b * ((1 - a) * M.pixels(v0 + 1, u0) + a * M.pixels(v0 + 1, u0 + 1));
      const double p = P.pixels(x.y, x.x), w = weight[i];
      n += w, sm += w * m, smm += w * m * m, sp += w * p, smp += w * m * p, spp += w * p * p;
    }
    return spp - (sp * (smm * sp - sm * smp) + smp * (n * smp - sm * sp)) / (n * smm - sm * sm);
  };
  // Coordinate search: the shift over ±1.2 px by 0.1 px, the scale over ±5 % by 0.5 %, then
  // both again about the best, by 0.02 px and 0.1 %.
  KnownShapeFit best;
  for (const auto& [step_px, reach_px, step_s, reach_s] :
       {std::tuple{0.1, 12, 0.005, 10}, std::tuple{0.02, 5, 0.001, 5}}) {
    double lowest = INFINITY;
    const Eigen::Vector2d d0 = best.d;
    for (int i = -reach_px; i <= reach_px; ++i)
      for (int j = -reach_px; j <= reach_px; ++j) {
        const KnownShapeFit f{d0 + step_px * Eigen::Vector2d(i, j), best.s};
        const double r = residual(f);
        if (r < lowest) lowest = r, best = f;
      }
    const double s0 = best.s;
    for (int k = -reach_s; k <= reach_s; ++k) {
      const KnownShapeFit f{best.d, s0 + step_s * k};
      const double r = residual(f);
      if (r < lowest) lowest = r, best = f;
    }
  }
  return best;
}

/** Pixels within 8 px of the true boundary at \p wMp, at least 4 px inside the image. */
cv::Mat1b boundaryBand(const Scene& s, const vpHomogeneousMatrix& wMp) {
  const TrueSection t = trueSection(*s.simulator->object(), wMp, s.config.image);
  const cv::Mat1f& c = t.coverage.pixels;
  const cv::Mat1b in = c >= 0.5f, out = c < 0.5f;
  cv::Mat1f d_in, d_out;
  cv::distanceTransform(in, d_in, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::distanceTransform(out, d_out, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const cv::Mat1b band = (d_in + d_out) < 8.0f;
  const cv::Rect inner(4, 4, c.cols - 8, c.rows - 8);
  cv::Mat1b kept = cv::Mat1b::zeros(c.size());
  band(inner).copyTo(kept(inner));
  return kept;
}

/** Mean, standard deviation and largest magnitude of a sample. */
struct Spread {
  double mean = 0, sd = 0, max_abs = 0;
  static Spread of(const std::vector<double>& x) {
    Spread s;
    for (double v : x) s.mean += v / x.size(), s.max_abs = std::max(s.max_abs, std::abs(v));
    for (double v : x) s.sd += (v - s.mean) * (v - s.mean) / x.size();
    s.sd = std::sqrt(s.sd);
    return s;
  }
};

/** The contour's errors against the known-shape bound (knownShapeFit), at the poses and
 *  from the far initial circles of coldStartAtRandomPoses(), the acquisition noise seeded
 *  by the pose: the contour, which finds 2h + 1 coefficients, against an estimator that
 *  knows the shape and finds only its position and size. Prints the spreads of both, and
 *  of the speckle-weighted fit; expects the contour's RMS centroid and area errors at most
 *  \p max_centroid_ratio and \p max_area_ratio times the (uniformly weighted) bound's. */
void againstTheKnownShapeBound(const std::string& name, double max_centroid_ratio, double max_area_ratio) {
  Scene& s = scene(name);
  Preprocessor pre(s.contour());
  PolarContour contour(s.contour());
  std::vector<double> ours[3], bound[3], weighted[3];  // centroid x, y [px]; area (relative)
  for (int seed = 1; seed <= kPoses; ++seed) {
    std::mt19937 rng(seed);
    const Pose pose = randomPoseInside(s, rng);
    const Circle init = farCircle(s, pose, rng);
    // Its own acquisition noise, seeded by the pose: the same B-scans whatever ran before.
    Slicer slicer(s.simulator->volume(), s.config.image, s.config.ultrasound.frame_noise_gray, seed);
    const BScan image = slicer.acquire(pose.matrix());
    const IntensityMaps& maps = pre.intensity(image);
    contour.initCircle(init.centre_px, init.radius_px);
    const ContourReport report = contour.segment(maps);
    ASSERT_TRUE(report.ok()) << name << " seed " << seed << ": " << report.message;
    const Accuracy a = accuracy(contour, s, pose.matrix());
    const FloatImage M = meanPowerImage(s, pose).linear;
    const cv::Mat1b band = boundaryBand(s, pose.matrix());
    const Eigen::Vector2d c = trueCircle(s, pose.matrix()).centre_px;
    const KnownShapeFit f = knownShapeFit(maps.linear, M, band, c, Weighting::uniform);
    const KnownShapeFit fw = knownShapeFit(maps.linear, M, band, c, Weighting::speckle);
    const double e[3] = {a.centroid_signed.x(), a.centroid_signed.y(), a.area_signed};
    const double b[3] = {f.d.x(), f.d.y(), f.s * f.s - 1}, bw[3] = {fw.d.x(), fw.d.y(), fw.s * fw.s - 1};
    for (int i = 0; i < 3; ++i) ours[i].push_back(e[i]), bound[i].push_back(b[i]), weighted[i].push_back(bw[i]);
  }
  auto rms = [](const std::vector<double>& x) {
    double ss = 0;
    for (double v : x) ss += v * v;
    return std::sqrt(ss / x.size());
  };
  auto largest = [](const std::vector<double>& x, const std::vector<double>& y) {
    double m = 0;
    for (std::size_t i = 0; i < x.size(); ++i) m = std::max(m, std::hypot(x[i], y[i]));
    return m;
  };
  std::cout << name << ", over " << kPoses << " poses (mean ± sd; largest):\n";
  for (const auto& [who, e] : {std::pair{"contour", ours}, std::pair{"known-shape bound", bound},
                               std::pair{"known shape, speckle-weighted", weighted}}) {
    const Spread x = Spread::of(e[0]), y = Spread::of(e[1]), a = Spread::of(e[2]);
    std::cout << "  " << who << ": centroid x " << x.mean << " ± " << x.sd << " px, y " << y.mean << " ± " << y.sd
              << " px; largest " << largest(e[0], e[1]) << " px; area " << 100 * a.mean << " ± " << 100 * a.sd
              << " %, largest " << 100 * a.max_abs << " %\n";
  }
  const double centroid_ratio = std::hypot(rms(ours[0]), rms(ours[1])) / std::hypot(rms(bound[0]), rms(bound[1]));
  const double area_ratio = rms(ours[2]) / rms(bound[2]);
  std::cout << "  RMS error, contour over bound: centroid " << centroid_ratio << ", area " << area_ratio << std::endl;
  EXPECT_LE(centroid_ratio, max_centroid_ratio) << name;
  EXPECT_LE(area_ratio, max_area_ratio) << name;
}

/** The probe's path of frame k: from probe.desired along a random direction at 0.1 mm and
 *  0.2° per frame, back through the start at frame 25, reversing at frame 75. */
Pose pathPose(const Config& config, const Eigen::Vector3d& dt, const Eigen::Vector3d& dr, int k) {
  const double s = k <= 25 ? k : k <= 75 ? 50 - k : k - 100;
  return moved(config, s * 0.1e-3 * dt, s * 0.2 * kDeg * dr);
}

void trackAlongAPath(const std::string& name, const Bounds& required = kTargets) {
  constexpr int kFrames = 100;
  Scene& s = scene(name);
  std::mt19937 rng(7);
  std::normal_distribution<double> N01;
  Eigen::Vector3d dt, dr;
  bool inside = false;
  while (!inside) {
    dt = Eigen::Vector3d(N01(rng), N01(rng), N01(rng)).normalized();
    dr = Eigen::Vector3d(N01(rng), N01(rng), N01(rng)).normalized();
    inside = insideImage(s, pathPose(s.config, dt, dr, 25)) && insideImage(s, pathPose(s.config, dt, dr, 75));
  }
  Preprocessor pre(s.contour());
  PolarContour contour(s.contour());
  Worst worst(name + " tracked over " + std::to_string(kFrames) + " frames");
  int max_steps = 0;
  for (int k = 0; k < kFrames; ++k) {
    const Pose pose = pathPose(s.config, dt, dr, k);
    const BScan image = s.simulator->slicer().acquire(pose.matrix());
    const std::string context = name + " frame " + std::to_string(k) + " " + describe(pose);
    ContourReport report;
    if (k == 0) {
      std::string why;
      const auto init = automaticInitialCircle(image, s.contour(), &why);
      ASSERT_TRUE(init.has_value()) << context << ": " << why;
      contour.initCircle(init->centre_px, init->radius_px);
      report = contour.segment(pre.intensity(image));
    } else {
      report = contour.track(pre.intensity(image));
      max_steps = std::max(max_steps, report.iterations);
    }
    ASSERT_TRUE(report.ok()) << context << ": lost: " << toString(report.status) << ": " << report.message;
    worst.add(accuracy(contour, s, pose.matrix()), context + ", " + std::to_string(report.iterations) + " steps");
  }
  std::cout << name << ": at most " << max_steps << " steps per tracked frame\n";
  worst.report(required);
}

/** The Fourier coefficients q of a circle of radius \p R about c + \p d, written about c
 *  on \p contour's sample angles: ρ(θ) = d·e + √(R² − |d × e|²). */
Eigen::VectorXd offCentreCircle(const PolarContour& contour, const Eigen::Vector2d& d, double R) {
  const Eigen::VectorXd& theta = contour.angles();
  const int N = int(theta.size()), h = contour.harmonics();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2 * h + 1);
  for (int n = 0; n < N; ++n) {
    const Eigen::Vector2d e(std::cos(theta(n)), std::sin(theta(n)));
    const double cr = d.x() * e.y() - d.y() * e.x();
    const double rho = d.dot(e) + std::sqrt(R * R - cr * cr);
    q(0) += rho / N;
    for (int k = 1; k <= h; ++k) {
      q(k) += 2 * rho * std::cos(k * theta(n)) / N;
      q(k + h) += 2 * rho * std::sin(k * theta(n)) / N;
    }
  }
  return q;
}

}  // namespace

TEST(PolarContour, RecentringAnOffCentreCircleGivesTheCircleAboutItsCentre) {
  ContourParameters c;
  PolarContour contour(c);
  // A circle of radius R about c + d, written about c: ρ(θ) = d·e + √(R² − |d × e|²).
  const Eigen::Vector2d c0(100, 120), d(3, -2);
  const double R = 30;
  contour.set(c0, offCentreCircle(contour, d, R));
  ASSERT_TRUE(contour.recentre());
  EXPECT_NEAR(contour.centre().x(), c0.x() + d.x(), 1e-3);
  EXPECT_NEAR(contour.centre().y(), c0.y() + d.y(), 1e-3);
  EXPECT_NEAR(contour.q()(0), R, 2e-3);
  EXPECT_LT(contour.q().tail(2 * contour.harmonics()).cwiseAbs().maxCoeff(), 2e-3);
}

TEST(PolarContour, MomentsAreThoseOfTheCurveNotOfThePolygonOfItsSamples) {
  // A circle of radius R about c + d, written about c (as above): exact moments πR², the
  // centroid c + d, μ20 = μ02 = πR⁴/4, μ11 = 0; the N-gon of the samples would lose
  // (2π/N)²/6 = 0.16 % of the area.
  ContourParameters c;
  PolarContour contour(c);
  const Eigen::Vector2d c0(100, 120), d(3, -2);
  const double R = 30;
  contour.set(c0, offCentreCircle(contour, d, R));
  const Moments m = contour.momentsPx();
  const double a = M_PI * R * R;
  EXPECT_NEAR(m.m00 / a, 1.0, 1e-6);
  EXPECT_NEAR(m.m10 / m.m00, c0.x() + d.x(), 1e-6);
  EXPECT_NEAR(m.m01 / m.m00, c0.y() + d.y(), 1e-6);
  EXPECT_NEAR(m.mu20() / (a * R * R / 4), 1.0, 1e-6);
  EXPECT_NEAR(m.mu02() / (a * R * R / 4), 1.0, 1e-6);
  EXPECT_NEAR(m.mu11() / (a * R * R / 4), 0.0, 1e-6);
  EXPECT_LT(Moments::ofPolygon(contour.pointsPx()).m00 / a, 1 - 1e-3);
  // In the probe plane: the same region through x = (u − u0)·s, y = v·s.
  const ImageGeometry g;
  const Moments p = contour.momentsProbe(g);
  const double s = g.pixel_m;
  EXPECT_NEAR(p.m00 / (a * s * s), 1.0, 1e-6);
  EXPECT_NEAR(p.m10 / p.m00, g.x(c0.x() + d.x()), 1e-9);
  EXPECT_NEAR(p.m01 / p.m00, g.y(c0.y() + d.y()), 1e-9);
  EXPECT_NEAR(p.mu20() / (m.mu20() * std::pow(s, 4)), 1.0, 1e-6);
}

TEST(PolarContour, CrossingItsOwnCentreIsRefused) {
  ContourParameters c;
  PolarContour contour(c);
  // ρ = 10 + 9.9 cos θ + 9 cos 2θ < 0 about θ = 1.9 rad: the curve passes behind its centre.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2 * c.harmonics + 1);
  q(0) = 10;
  q(1) = 9.9;
  q(2) = 9;
  contour.set({100, 100}, q);
  const Eigen::Vector2d before = contour.centre();
  EXPECT_FALSE(contour.recentre());
  EXPECT_EQ(contour.centre(), before);
  EXPECT_EQ(contour.q(), q);
}

TEST(PolarContour, RecentresOnTheCentroidOfAStarShapedCurve) {
  ContourParameters c;
  PolarContour contour(c);
  const Eigen::Vector2d c0(100, 120), d(3, -2);
  contour.set(c0, offCentreCircle(contour, d, 30));
  const Moments before = contour.momentsPx();
  ASSERT_TRUE(contour.recentre());
  EXPECT_NEAR((contour.centre() - (c0 + d)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(contour.momentsPx().m00 / before.m00, 1.0, 1e-6);
}

TEST(PolarContour, NotStarShapedAboutItsCentroidMovesPartOfTheWay) {
  // ρ > 0 everywhere, but rays from the centroid cross the curve more than once: the centre
  // moves towards the centroid only as far as the curve stays star-shaped about it, and the
  // region is kept.
  ContourParameters c;
  PolarContour contour(c);
  // ρ = 10 + 8 cos θ + 6 cos 2θ ≥ 2.67 px; about its centroid, 10.3 px along x, the polar
  // angle turns back (dφ/dψ ≥ −0.06).
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2 * c.harmonics + 1);
  q(0) = 10;
  q(1) = 8;
  q(2) = 6;
  const Eigen::Vector2d c0(100, 100);
  contour.set(c0, q);
  const Eigen::Vector2d g = contour.centroidPx();
  const double area = contour.momentsPx().m00;
  ASSERT_TRUE(contour.recentre());
  const double t = (contour.centre() - c0).dot(g - c0) / (g - c0).squaredNorm();
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 1.0 - 1e-9) << "moved to " << contour.centre().transpose() << ", centroid " << g.transpose();
  EXPECT_NEAR(contour.momentsPx().m00 / area, 1.0, 1e-3);
}

TEST(PolarContour, RejectsTooFewSamplesForTheHarmonics) {
  ContourParameters c;
  c.harmonics = 8;
  c.samples = 16;
  EXPECT_THROW(PolarContour{c}, InputError);
}

TEST(PolarContour, EllipsoidFromAutomaticInitialisation) { coldStartAtRandomPoses("ellipsoid", false); }
TEST(PolarContour, EggFromAutomaticInitialisation) { coldStartAtRandomPoses("egg", false); }
TEST(PolarContour, HeartInWaterFromAutomaticInitialisation) { coldStartAtRandomPoses("heart", false, kHeartColdFloor); }
TEST(PolarContour, EllipsoidFromAFarCircle) { coldStartAtRandomPoses("ellipsoid", true); }
TEST(PolarContour, EggFromAFarCircle) { coldStartAtRandomPoses("egg", true, kEggFarFloor); }
TEST(PolarContour, HeartInWaterFromAFarCircle) { coldStartAtRandomPoses("heart", true, kHeartColdFloor); }
// Without speckle the method meets kTargets, so that the gap of the speckled results is the speckle, not a bias of
// the method; the heart's area error is the slice thickness (the image shows the section averaged over the elevation
// beam). Measured: docs/accuracy.md.
constexpr Bounds kWithoutSpeckle{0.985, 0.3, 0.02, 0.2};
TEST(PolarContour, EllipsoidWithoutSpeckle) { withoutSpeckleAtRandomPoses("ellipsoid", kWithoutSpeckle); }
TEST(PolarContour, EggWithoutSpeckle) { withoutSpeckleAtRandomPoses("egg", kWithoutSpeckle); }
TEST(PolarContour, HeartInWaterWithoutSpeckle) { withoutSpeckleAtRandomPoses("heart", kWithoutSpeckle); }
// Bars (centroid, area): the contour's RMS errors over the known-shape bound's as measured (docs/accuracy.md), + ~10 %.
TEST(PolarContour, EllipsoidAgainstTheKnownShapeBound) { againstTheKnownShapeBound("ellipsoid", 1.25, 1.25); }
TEST(PolarContour, EggAgainstTheKnownShapeBound) { againstTheKnownShapeBound("egg", 1.15, 0.95); }
TEST(PolarContour, HeartInWaterAgainstTheKnownShapeBound) { againstTheKnownShapeBound("heart", 1.2, 1.2); }
TEST(PolarContour, TracksTheEllipsoidOver100Frames) { trackAlongAPath("ellipsoid", kEllipsoidTrackingFloor); }
TEST(PolarContour, TracksTheEggOver100Frames) { trackAlongAPath("egg", kEggTrackingFloor); }
TEST(PolarContour, TracksTheHeartInWaterOver100Frames) { trackAlongAPath("heart", kHeartTrackingFloor); }

namespace {

/** The status of the contour started from the circle (\p centre, \p init_radius_px) on
 *  \p image. */
ContourReport segmentDisc(const BScan& image, ContourParameters c, double init_radius_px,
                          Eigen::Vector2d centre = {128, 128}) {
  Preprocessor pre(c);
  PolarContour contour(c);
  contour.initCircle(centre, init_radius_px);
  return contour.segment(pre.intensity(image));
}

}  // namespace

TEST(PolarContourStatus, ConvergedOnADarkAndOnABrightDisc) {
  for (const auto& [inside, outside] : {std::pair{60, 160}, std::pair{180, 20}}) {
    const ContourReport r = segmentDisc(noisyDisc(inside, outside, 40, 1, 8), ContourParameters{}, 55, {133, 124});
    EXPECT_EQ(r.status, ContourStatus::converged) << inside << " in " << outside << ": " << r.message;
  }
}

TEST(PolarContour, CaptureBandReachesTheWallBeyondASeedWellInsideALargeDisc) {
  // A seed circle of 40 px in a dark disc of 70 px, on the grey levels (real_bmode.yaml's
  // intensity): the capture's outside band (8 px) lies in the disc, which then looks the same on
  // both sides of the curve, and the curve wanders; one as wide as the curve's mean radius reads
  // the wall and the curve grows to it.
  const BScan disc = noisyDisc(40, 160, 70, 3, 8);
  const double true_area = M_PI * 70 * 70;
  for (const double ratio : {0.0, 1.0}) {
    ContourParameters c;
    c.intensity = IntensityKind::log;
    c.capture_band_ratio = ratio;
    Preprocessor pre(c);
    PolarContour contour(c);
    contour.initCircle({128, 128}, 40);
    const ContourReport r = contour.segment(pre.intensity(disc));
    const double area = contour.momentsPx().m00;
    std::cout << "capture_band_ratio " << ratio << ": " << r.message << ", area " << area << " px^2 (true " << true_area
              << ")\n";
    if (ratio == 0.0) {
      EXPECT_FALSE(r.ok() && std::abs(area / true_area - 1) < 0.02) << r.message;
    } else {
      EXPECT_EQ(r.status, ContourStatus::converged) << r.message;
      EXPECT_NEAR(area / true_area, 1.0, 0.02) << r.message;
    }
  }
}

TEST(PolarContourStatus, CollapsedOnADiscSmallerThanTheMinimumRadius) {
  ContourParameters c;
  c.min_radius_px = 10;
  const ContourReport r = segmentDisc(noisyDisc(20, 200, 6, 1, 8), c, 14);
  EXPECT_EQ(r.status, ContourStatus::collapsed) << r.message;
}

TEST(PolarContourStatus, LeftTheImageOnADiscCutByTheBorder) {
  // A disc centred 10 px from the right border: its contour runs along the border.
  const ImageGeometry g;
  cv::Mat1b img(g.height, g.width, uchar(180));
  cv::circle(img, cv::Point(240, 128), 40, cv::Scalar(40), cv::FILLED);
  ContourParameters c;
  Preprocessor pre(c);
  PolarContour contour(c);
  contour.initCircle({225, 128}, 15);
  const ContourReport r = contour.segment(pre.intensity(BScan(img, g)));
  EXPECT_EQ(r.status, ContourStatus::left_image) << r.message;
}

TEST(PolarContourStatus, LowContrastWithoutAnObject) {
  const ContourReport r = segmentDisc(noisyDisc(120, 120, 40, 1, 8), ContourParameters{}, 40);
  EXPECT_EQ(r.status, ContourStatus::low_contrast) << r.message;
}

TEST(PolarContourStatus, LowContrastWhenThePolarityIsTheWrongOne) {
  ContourParameters c;
  c.contrast = ContrastKind::dark;
  const ContourReport r = segmentDisc(noisyDisc(200, 60, 40, 1, 8), c, 45);
  EXPECT_EQ(r.status, ContourStatus::low_contrast) << r.message;
}

TEST(PolarContourStatus, WeakEdgeWhenTheCurveSitsInsideUniformTissue) {
  // One step from a circle well outside a dark disc: the interior holds the disc (contrast),
  // but the curve itself sees no edge.
  ContourParameters c;
  c.max_iterations = 1;
  const ContourReport r = segmentDisc(noisyDisc(20, 180, 50, 1, 8), c, 65);
  EXPECT_EQ(r.status, ContourStatus::weak_edge) << r.message;
}

TEST(PolarContourStatus, NotConvergedWhenStoppedEarly) {
  ContourParameters c;
  c.max_iterations = 1;
  const ContourReport r = segmentDisc(noisyDisc(20, 180, 50, 1, 8), c, 56);
  EXPECT_EQ(r.status, ContourStatus::not_converged) << r.message;
}

TEST(PolarContourStatus, NotStarShapedWhenTheCurveCrossesItsCentre) {
  ContourParameters c;
  PolarContour contour(c);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2 * c.harmonics + 1);
  q(0) = 10;
  q(1) = 9.9;
  q(2) = 9;
  contour.set({128, 128}, q);
  Preprocessor pre(c);
  const ContourReport r = contour.track(pre.intensity(noisyDisc(20, 180, 20, 1, 8)));
  EXPECT_EQ(r.status, ContourStatus::not_star_shaped) << r.message;
}

TEST(PolarContour, RecentringACurveNotStarShapedAboutItsCentroidMovesPartWayAndKeepsTheCurve) {
  ContourParameters c;
  PolarContour contour(c);
  // A strongly lobed curve about (100, 100) whose centroid is far off its centre.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2 * c.harmonics + 1);
  q(0) = 20;
  q(1) = 10;
  q(3) = 4;
  contour.set({100, 100}, q);
  const std::vector<Eigen::Vector2d> before = contour.pointsPx();
  const Eigen::Vector2d g = contour.centroidPx();
  ASSERT_TRUE(contour.recentre());
  // The centre moved towards the centroid (not beyond), and the curve is the same curve up
  // to the truncation of ρ about the new centre to h harmonics.
  const Eigen::Vector2d moved = contour.centre() - Eigen::Vector2d(100, 100);
  EXPECT_GE(moved.dot(g - Eigen::Vector2d(100, 100)), 0.0);
  EXPECT_LE(moved.norm(), (g - Eigen::Vector2d(100, 100)).norm() + 1e-9);
  for (const Eigen::Vector2d& p : before) {
    const Eigen::Vector2d d = p - contour.centre();
    EXPECT_NEAR(contour.rho(std::atan2(d.y(), d.x())), d.norm(), 1.0);  // truncation to h harmonics
  }
}

namespace {

/** Mean signed area error [fraction] and RMS centroid error [px] of the contour over
 *  \p trials speckled discs of radius 24 px at (128.3, 127.6): the power \p inside in a
 *  background \p outside blurred by a Gaussian of σ 0.7 px (the PSF), times fully developed
 *  speckle (|complex Gaussian|², correlated over ~2 px laterally as in the B-scans); J is
 *  that smoothed by smoothing_px. */
std::pair<double, double> speckledDiscErrors(double inside, double outside, int edge_fit_iterations, int trials) {
  constexpr double R = 24;
  const Eigen::Vector2d c(128.3, 127.6);
  const ImageGeometry g;
  ContourParameters config;
  config.edge_fit.iterations = edge_fit_iterations;
  cv::Mat1f mean(g.height, g.width);
  for (int v = 0; v < g.height; ++v)
    for (int u = 0; u < g.width; ++u) mean(v, u) = float((Eigen::Vector2d(u, v) - c).norm() < R ? inside : outside);
  cv::GaussianBlur(mean, mean, cv::Size(), 0.7, 0.7, cv::BORDER_REPLICATE);
  cv::RNG rng(3);
  double area_sum = 0, centroid_ss = 0;
  for (int i = 0; i < trials; ++i) {
    cv::Mat1f re(mean.size()), im(mean.size());
    rng.fill(re, cv::RNG::NORMAL, 0, 1);
    rng.fill(im, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(re, re, cv::Size(), 1.0, 0.01);
    cv::GaussianBlur(im, im, cv::Size(), 1.0, 0.01);
    cv::Mat1f speckle = re.mul(re) + im.mul(im);
    speckle /= cv::mean(speckle)[0];
    IntensityMaps maps{FloatImage(g), SmoothedMap(g)};
    maps.linear.pixels = mean.mul(speckle);
    cv::GaussianBlur(maps.linear.pixels, maps.smoothed.pixels, cv::Size(), config.smoothing_px, config.smoothing_px,
                     cv::BORDER_REPLICATE);
    PolarContour contour(config);
    contour.initCircle(c + Eigen::Vector2d(3, -2), 1.5 * R);
    const ContourReport r = contour.segment(maps);
    EXPECT_TRUE(r.ok()) << r.message;
    const Moments m = contour.momentsPx();
    area_sum += m.m00 / (M_PI * R * R) - 1;
    centroid_ss += (Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00) - c).squaredNorm();
  }
  return {area_sum / trials, std::sqrt(centroid_ss / trials)};
}

}  // namespace

// The edge fit cuts the RMS centroid error by at least a quarter and adds less than 0.5 % to the mean area error (the
// default noise floor keeps the area's pull towards the bright side; measured: docs/accuracy.md).
TEST(PolarContour, EdgeFitCutsTheCentroidErrorOnSpeckledDiscs) {
  constexpr int kTrials = 30;
  for (const auto& [inside, outside, name] :
       {std::tuple{1.0, 1e-5, "bright disc in water"}, std::tuple{1.0 / 16, 1.0, "dark disc in tissue"}}) {
    const auto [area_without, centroid_without] = speckledDiscErrors(inside, outside, 0, kTrials);
    const auto [area_with, centroid_with] = speckledDiscErrors(inside, outside, 3, kTrials);
    std::cout << name << ", over " << kTrials << " speckle patterns, mean area error and RMS centroid error: without "
              << "the edge fit " << 100 * area_without << " %, " << centroid_without << " px; with it "
              << 100 * area_with << " %, " << centroid_with << " px\n";
    EXPECT_LT(centroid_with, 0.75 * centroid_without) << name;
    EXPECT_LT(std::abs(area_with), std::abs(area_without) + 0.005) << name;
  }
}

TEST(PolarContour, HalfWayLevelOfABlurredDiscIsCorrectedForItsCurvature) {
  // A noise-free disc of radius R = 12 px in the power domain, blurred by a Gaussian of
  // σ_b = 2 px: its half-way level lies ½σ_b²/R = 0.17 px inside, 2.8 % of the area (eq. B).
  constexpr double R = 12, kSigma = 2;
  const Eigen::Vector2d c(128.3, 127.6);
  const ImageGeometry g;
  constexpr int kSuper = 8;
  FloatImage J(g);
  for (int v = 0; v < g.height; ++v)
    for (int u = 0; u < g.width; ++u) {
      int in = 0;
      for (int i = 0; i < kSuper * kSuper; ++i)
        in +=
            (Eigen::Vector2d(u + (i % kSuper + 0.5) / kSuper - 0.5, v + (i / kSuper + 0.5) / kSuper - 0.5) - c).norm() <
            R;
      J.pixels(v, u) = float(0.01 + 0.99 * in / (kSuper * kSuper));
    }
  IntensityMaps maps{J, SmoothedMap(g)};
  cv::GaussianBlur(J.pixels, maps.smoothed.pixels, cv::Size(), kSigma, kSigma, cv::BORDER_REPLICATE);
  ContourParameters config;
  config.smoothing_px = kSigma;
  config.psf_sigma_px = 0;
  config.min_radius_px = 2;
  config.edge_fit.iterations = 0;  // the region force's own half-way level, which b corrects
  PolarContour contour(config);
  contour.initCircle(c + Eigen::Vector2d(2, -1), 16);
  const ContourReport r = contour.segment(maps);
  ASSERT_TRUE(r.ok()) << r.message;
  const Moments m = contour.momentsPx();
  const double area_error = m.m00 / (M_PI * R * R) - 1;
  const Eigen::Vector2d centroid(m.m10 / m.m00, m.m01 / m.m00);
  std::cout << "blurred disc: area error " << 100 * area_error << " %, centroid error " << (centroid - c).norm()
            << " px\n";
  EXPECT_LT(std::abs(area_error), 0.005);
  EXPECT_LT((centroid - c).norm(), 0.02);
}

namespace {

/** The area [px²] of the contour segmented in \p image from a circle of radius 40 at the
 *  image centre, or −1 when it fails. */
double segmentedArea(const BScan& image) {
  const ContourParameters c;
  Preprocessor pre(c);
  PolarContour contour(c);
  contour.initCircle({128, 128}, 40);
  return contour.segment(pre.intensity(image)).ok() ? contour.momentsPx().m00 : -1;
}

}  // namespace

TEST(PolarContourScan, PixelsOutsideTheScanDoNotActOnTheCurve) {
  // A dark disc of radius 30; 6 px beyond its right edge the scan ends, and outside it lies an
  // overlay of saturated white (text, a colour bar). Marked as outside the scan, the overlay
  // leaves the curve where the disc alone puts it; unmarked, it pulls the outside means up.
  const BScan clean = noisyDisc(40, 140, 30, 1, 8);
  const double reference = segmentedArea(clean);
  ASSERT_GT(reference, 0);
  BScan overlaid = clean;
  overlaid.pixels = clean.pixels.clone();
  overlaid.pixels.colRange(164, overlaid.pixels.cols).setTo(255);
  BScan masked = overlaid;
  masked.scan = cv::Mat1b(clean.pixels.size(), uchar(255));
  masked.scan.colRange(164, masked.scan.cols).setTo(0);
  const double with_mask = segmentedArea(masked), without_mask = segmentedArea(overlaid);
  ASSERT_GT(with_mask, 0);
  EXPECT_NEAR(with_mask / reference, 1.0, 0.01) << "with the scan mask";
  EXPECT_GT(std::abs(without_mask / reference - 1.0), 2 * std::abs(with_mask / reference - 1.0))
      << "the overlay should disturb the curve when it is not marked outside the scan: " << without_mask << " vs "
      << reference;
}

TEST(PolarContourScan, ACurveReachingOutsideTheScanHasLeftTheImage) {
  // The scan ends inside the disc: the object is cut by the scan's edge, as by the image's.
  BScan image = noisyDisc(40, 140, 30, 1, 8);
  image.scan = cv::Mat1b(image.pixels.size(), uchar(255));
  image.scan.colRange(150, image.scan.cols).setTo(0);
  image.pixels.colRange(150, image.pixels.cols).setTo(0);
  const ContourParameters c;
  Preprocessor pre(c);
  PolarContour contour(c);
  contour.initCircle({128, 128}, 20);
  const ContourReport r = contour.segment(pre.intensity(image));
  EXPECT_EQ(r.status, ContourStatus::left_image) << r.message;
  EXPECT_NE(r.message.find("outside the scan region"), std::string::npos) << r.message;
}
