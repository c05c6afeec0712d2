#pragma once
// The simulated scenes of the shipped configs, for the tests that need their B-scans and true
// sections: each volume built (or loaded from the tests' volume cache) once per test process;
// and the noisy disc, the simplest B-scan with an object.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include <opencv2/imgproc.hpp>

#include "usvs/BScan.h"
#include "usvs/Config.h"
#include "usvs/Pose.h"
#include "usvs/Simulator.h"

namespace usvs::test {

/** One simulated scene: a config of the project and its simulator. */
struct Scene {
  Config config;
  std::unique_ptr<Simulator> simulator;
  /** The config's contour in pixels of its B-scans. */
  ContourParameters contour() const { return config.contour.inPixels(config.image.pixel_m); }
};

/** The scene of config/\p file, its volume in the cache USVS_TEST_VOLUMES (tests/CMakeLists.txt). */
inline Scene& sceneOfConfig(const std::string& file) {
  static std::map<std::string, Scene> scenes;
  auto it = scenes.find(file);
  if (it != scenes.end()) return it->second;
  const std::string path = (std::filesystem::path(USVS_SOURCE_DIR) / "config" / file).string();
  Scene s{loadConfig(path, {std::string("volume.cache_dir=") + USVS_TEST_VOLUMES}), nullptr};
  s.simulator = std::make_unique<Simulator>(s.config, nullptr);
  return scenes.emplace(file, std::move(s)).first->second;
}

/** A disc of grey level \p inside and radius \p radius_px [px] centred in a default B-scan
 *  (256², 0.2 mm) of grey level \p outside, plus Gaussian noise of standard deviation
 *  \p noise_sd grey levels drawn from cv::RNG(\p seed). */
inline BScan noisyDisc(int inside, int outside, double radius_px, std::uint64_t seed, double noise_sd) {
  const ImageGeometry g;
  cv::Mat1b img(g.height, g.width, uchar(outside));
  cv::circle(img, cv::Point(g.width / 2, g.height / 2), int(std::lround(radius_px)), cv::Scalar(inside), cv::FILLED);
  cv::Mat1f noise(img.size());
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, noise_sd);
  cv::Mat1f f;
  img.convertTo(f, CV_32F);
  f += noise;
  f.convertTo(img, CV_8U);
  return BScan(img, g);
}

/** A failing random case's pose, for the test's message. */
inline std::string poseText(const vpHomogeneousMatrix& wMp) {
  const auto p = Pose::fromMatrix(wMp).vector();
  std::ostringstream os;
  os << "wMp (t [m], θu [rad]) = (" << p[0] << ", " << p[1] << ", " << p[2] << ", " << p[3] << ", " << p[4] << ", "
     << p[5] << ")";
  return os.str();
}

}  // namespace usvs::test
