#pragma once
// The simulated scenes of the shipped configs, for the tests that need their B-scans and true
// sections: each volume built (or loaded from the tests' volume cache) once per test process.
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "usvs/Config.h"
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

}  // namespace usvs::test
