// The polar Fourier active contour (issue 4): accuracy against the true section on
// simulated B-scans of three shapes and both contrasts, from a near and a far initial
// circle, over a tracked sequence, and its failure detection.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include "usvs/ContourInitialisation.h"
#include "usvs/Error.h"
#include "usvs/GroundTruth.h"
#include "usvs/PolarContour.h"
#include "usvs/Preprocessing.h"
#include "usvs/Simulator.h"

using namespace usvs;

namespace {

constexpr double kDeg = M_PI / 180.0;

/** One simulated scene: an object shape in a contrast, its volume built once. */
struct Scene {
  std::string name;
  Config config;
  std::unique_ptr<Simulator> simulator;
};

/** The scene \p name: ellipsoid / egg (dark in tissue), heart (lobed, bright in water). */
Scene& scene(const std::string& name) {
  static std::map<std::string, Scene> scenes;
  auto it = scenes.find(name);
  if (it != scenes.end()) return it->second;
  const char* dir = std::getenv("USVS_TEST_DATA");
  const std::string cache = (std::filesystem::path(dir ? dir : ".") / "contour_volumes").string();
  std::vector<std::string> overrides{"volume.cache_dir=" + cache};
  if (name == "ellipsoid") overrides.push_back("object.shape=ellipsoid");
  if (name == "egg") overrides.push_back("object.shape=egg");
  if (name == "heart")
    for (const char* o : {"object.shape=lobed", "ultrasound.background_echogenicity_db=-70",
                          "ultrasound.object_echogenicity_db=0"})
      overrides.push_back(o);
  Scene s{name, loadConfig(defaultConfigPath(), overrides), nullptr};
  s.simulator = std::make_unique<Simulator>(s.config, nullptr);
  return scenes.emplace(name, std::move(s)).first->second;
}

/** A pose near probe.desired: ±3 mm lateral, ±2 mm depth, ±4 mm elevation, ±6° tilts,
 *  ±15° in-plane rotation. */
Pose randomPose(const Config& config, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  Pose p = config.probe.desired;
  p.t_m += Eigen::Vector3d(3e-3 * U(rng), 2e-3 * U(rng), 2e-3 * U(rng));
  p.thetau_rad += Eigen::Vector3d(4 * kDeg * U(rng), 4 * kDeg * U(rng), 15 * kDeg * U(rng));
  return p;
}

/** Whether the true section at \p p stays 4 px away from the image border. */
bool insideImage(const Scene& s, const Pose& p) {
  const TrueSection t = trueSection(*s.simulator->object(), p.matrix(), s.config.image);
  if (!t.cuts) return false;
  cv::Mat1b in = t.coverage.pixels > 0.f;
  const cv::Rect box = cv::boundingRect(in);
  return box.x >= 4 && box.y >= 4 && box.br().x <= in.cols - 4 && box.br().y <= in.rows - 4;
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
  double area_signed = 0;           ///< (a − a_true)/a_true
  Eigen::Vector2d centroid_signed{0, 0};  ///< centroid − true centroid [px]
  std::string text() const {
    std::ostringstream os;
    os << "Dice " << dice << ", area error " << 100 * area_rel << " % (signed " << 100 * area_signed
       << " %), centroid error " << centroid_px << " px (" << centroid_signed.transpose()
       << "), mean radial distance " << mean_distance_px << " px";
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

void expectAccurate(const Accuracy& a, const std::string& context) {
  EXPECT_GE(a.dice, 0.97) << context << ": " << a.text();
  EXPECT_LE(a.mean_distance_px, 1.0) << context << ": " << a.text();
  EXPECT_LE(a.area_rel, 0.02) << context << ": " << a.text();
  EXPECT_LE(a.centroid_px, 0.5) << context << ": " << a.text();
}

/** Worst values over a run, printed at the end of each accuracy test. */
struct Worst {
  Accuracy w{1, 0, 0, 0};
  void add(const Accuracy& a) {
    w.dice = std::min(w.dice, a.dice);
    w.area_rel = std::max(w.area_rel, a.area_rel);
    w.centroid_px = std::max(w.centroid_px, a.centroid_px);
    w.mean_distance_px = std::max(w.mean_distance_px, a.mean_distance_px);
  }
};

/** The true section's centroid [px] and equivalent radius √(a/π) [px]. */
Circle trueCircle(const Scene& s, const vpHomogeneousMatrix& wMp) {
  const ImageGeometry& g = s.config.image;
  const TrueSection truth = trueSection(*s.simulator->object(), wMp, g);
  return Circle{{g.u(truth.features.xg), g.v(truth.features.yg)}, std::sqrt(truth.features.a / M_PI) / g.pixel_m};
}

constexpr int kPoses = 20;

void coldStartAtRandomPoses(const std::string& name, bool far_init) {
  Scene& s = scene(name);
  Preprocessor pre(s.config.contour);
  PolarContour contour(s.config.contour);
  Worst worst;
  for (int seed = 1; seed <= kPoses; ++seed) {
    std::mt19937 rng(seed);
    const Pose pose = randomPoseInside(s, rng);
    const BScan image = s.simulator->slicer().acquire(pose.matrix());
    std::ostringstream context;
    context << name << " seed " << seed << " " << describe(pose);
    Circle init;
    if (far_init) {
      // The paper's Fig. 2a: a circle 1.5–2× the object's size, offset by 20 % of its radius.
      const Circle t = trueCircle(s, pose.matrix());
      std::uniform_real_distribution<double> scale(1.5, 2.0), angle(0, 2 * M_PI);
      const double phi = angle(rng);
      init = Circle{t.centre_px + 0.2 * t.radius_px * Eigen::Vector2d(std::cos(phi), std::sin(phi)),
                    scale(rng) * t.radius_px};
    } else {
      std::string why;
      const auto found = automaticInitialCircle(image, s.config.contour, &why);
      ASSERT_TRUE(found.has_value()) << context.str() << ": " << why;
      init = *found;
    }
    context << ", initial circle " << init.centre_px.transpose() << " r " << init.radius_px;
    contour.initCircle(init.centre_px, init.radius_px);
    const ContourReport report = contour.segment(pre.intensity(image));
    ASSERT_TRUE(report.ok()) << context.str() << ": " << toString(report.status) << ": " << report.message;
    const Accuracy a = accuracy(contour, s, pose.matrix());
    worst.add(a);
    expectAccurate(a, context.str());
  }
  std::cout << name << (far_init ? " far circle" : " automatic init") << ", worst over " << kPoses
            << " poses: " << worst.w.text() << std::endl;
}

}  // namespace

TEST(PolarContour, RecentringAnOffCentreCircleGivesTheCircleAboutItsCentre) {
  ContourConfig c;
  PolarContour contour(c);
  // A circle of radius R about c + d, written about c: ρ(θ) = d·e + √(R² − |d × e|²).
  const Eigen::Vector2d c0(100, 120), d(3, -2);
  const double R = 30;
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
  contour.set(c0, q);
  ASSERT_TRUE(contour.recentre());
  EXPECT_NEAR(contour.centre().x(), c0.x() + d.x(), 1e-3);
  EXPECT_NEAR(contour.centre().y(), c0.y() + d.y(), 1e-3);
  EXPECT_NEAR(contour.q()(0), R, 2e-3);
  EXPECT_LT(contour.q().tail(2 * h).cwiseAbs().maxCoeff(), 2e-3);
}

TEST(PolarContour, NotStarShapedAboutItsCentroidIsRefused) {
  ContourConfig c;
  PolarContour contour(c);
  // ρ = 10 + 9.9 cos θ + 9 cos 2θ: its centroid lies where rays cross the curve twice.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2 * c.harmonics + 1);
  q(0) = 10;
  q(1) = 9.9;
  q(2) = 9;
  contour.set({100, 100}, q);
  const Eigen::Vector2d before = contour.centre();
  EXPECT_FALSE(contour.recentre());
  EXPECT_EQ(contour.centre(), before);
}

TEST(PolarContour, RejectsTooFewSamplesForTheHarmonics) {
  ContourConfig c;
  c.harmonics = 8;
  c.samples = 16;
  EXPECT_THROW(PolarContour{c}, InputError);
}

TEST(PolarContour, EllipsoidFromAutomaticInitialisation) { coldStartAtRandomPoses("ellipsoid", false); }
TEST(PolarContour, EggFromAutomaticInitialisation) { coldStartAtRandomPoses("egg", false); }
TEST(PolarContour, HeartInWaterFromAutomaticInitialisation) { coldStartAtRandomPoses("heart", false); }
TEST(PolarContour, EllipsoidFromAFarCircle) { coldStartAtRandomPoses("ellipsoid", true); }
TEST(PolarContour, EggFromAFarCircle) { coldStartAtRandomPoses("egg", true); }
TEST(PolarContour, HeartInWaterFromAFarCircle) { coldStartAtRandomPoses("heart", true); }
