// Speed of the polar contour on simulated 256 × 256 B-scans, one JSON line per
// config on stdout:
//  - tracking: the previous frame's contour → the current frame (preprocessing + track()),
//    along a probe path of 0.1 mm and 0.2° per frame with fresh acquisition noise;
//  - cold start: preprocessing + segment() from a far circle (1.75× the true section's
//    equivalent radius, centre offset by 20 % of it), what `usvs segment` reports as time_ms.
// Run it on one core: taskset -c 0 build-bench/bench_contour [CONFIG.yaml ...] [--set KEY=VALUE ...]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include <visp3/core/vpThetaUVector.h>
#include <visp3/core/vpTranslationVector.h>
#include <nlohmann/json.hpp>

#include "usvs/GroundTruth.h"
#include "usvs/PolarContour.h"
#include "usvs/Preprocessing.h"
#include "usvs/Simulator.h"

using namespace usvs;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

/** probe.desired after k frames of 0.1 mm and 0.2° along fixed directions, back and forth
 *  with a period of 100 frames. */
vpHomogeneousMatrix pathPose(const Config& config, int k) {
  const int p = k % 100;
  const double s = p <= 25 ? p : p <= 75 ? 50 - p : p - 100;
  const double dt = s * 0.1e-3 / std::sqrt(3.0), dr = s * 0.2 * M_PI / 180 / std::sqrt(3.0);
  return config.probe.desired.matrix() *
         vpHomogeneousMatrix(vpTranslationVector(dt, -dt, dt), vpThetaUVector(dr, dr, -dr));
}

nlohmann::json bench(const std::string& path, const std::vector<std::string>& overrides) {
  constexpr int kFrames = 500, kColdStarts = 200;
  const Config config = loadConfig(path, overrides);
  Simulator sim(config, &std::cerr);
  const ContourParameters parameters = config.contour.inPixels(config.image.pixel_m);
  Preprocessor pre(parameters);
  PolarContour contour(parameters);
  const ImageGeometry& g = config.image;

  std::vector<double> cold_ms, cold_steps;
  const TrueSection truth = trueSection(*sim.object(), config.probe.desired.matrix(), g);
  const double r = std::sqrt(truth.features.a / M_PI) / g.pixel_m;
  const Eigen::Vector2d centre(g.u(truth.features.xg) + 0.2 * r, g.v(truth.features.yg));
  BScan image;
  for (int i = 0; i < kColdStarts; ++i) {
    sim.slicer().acquire(config.probe.desired.matrix(), image);
    const auto t = Clock::now();
    const IntensityMaps& maps = pre.intensity(image);
    contour.initCircle(centre, 1.75 * r);
    const ContourReport report = contour.segment(maps);
    cold_ms.push_back(msSince(t));
    cold_steps.push_back(report.iterations);
  }

  std::vector<double> track_ms, track_steps;
  int lost = 0;
  for (int k = 0; k < kFrames; ++k) {
    sim.slicer().acquire(pathPose(config, k), image);
    const auto t = Clock::now();
    const IntensityMaps& maps = pre.intensity(image);
    const ContourReport report = k == 0 ? contour.segment(maps) : contour.track(maps);
    if (k > 0) {
      track_ms.push_back(msSince(t));
      track_steps.push_back(report.iterations);
    }
    lost += !report.ok();
  }
  const auto t = Clock::now();
  for (int i = 0; i < kColdStarts; ++i) pre.intensity(image);
  const double pre_ms = msSince(t) / kColdStarts;
  return {{"config", path},
          {"image_px", {g.width, g.height}},
          {"tracking_median_ms", median(track_ms)},
          {"tracking_steps_median", median(track_steps)},
          {"tracking_failures", lost},
          {"cold_start_median_ms", median(cold_ms)},
          {"cold_start_steps_median", median(cold_steps)},
          {"preprocess_mean_ms", pre_ms}};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> configs, overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc)
      overrides.push_back(argv[++i]);
    else
      configs.push_back(a);
  }
  if (configs.empty()) configs.push_back(defaultConfigPath());
  try {
    for (const std::string& c : configs) std::cout << bench(c, overrides).dump() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "bench_contour: " << e.what() << std::endl;
    return 2;
  }
  return 0;
}
