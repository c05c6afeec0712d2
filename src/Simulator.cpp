#include "usvs/Simulator.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "usvs/Error.h"
#include "usvs/SpeckleSimulator.h"
#include "usvs/VolumeIO.h"

namespace fs = std::filesystem;

namespace usvs {
namespace {

/** FNV-1a, 64 bits: a stable hash of the volume parameters for the cache file name. */
std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::string volumeCachePath(const Config& config) {
  char name[64];
  std::snprintf(name, sizeof name, "volume_%016llx.mhd", static_cast<unsigned long long>(fnv1a(volumeKeyYaml(config))));
  return (fs::path(config.volume.cache_dir) / name).string();
}

Volume obtainVolume(const Config& config, const ObjectShape* object, std::ostream* log, double* build_s,
                    double* load_s) {
  const VolumeConfig& vc = config.volume;
  const double max_bytes = vc.max_memory_mb * 1048576.0;
  if (build_s) *build_s = 0;
  if (load_s) *load_s = 0;
  const auto start = std::chrono::steady_clock::now();
  if (vc.source == VolumeSource::mhd || vc.source == VolumeSource::file) {
    Volume v = readVolumeFile(vc.path, GreyWindow{vc.window_min, vc.window_max}, max_bytes);
    if (load_s) *load_s = secondsSince(start);
    return v;
  }
  if (vc.source == VolumeSource::png_stack) {
    Volume v = readPngStack(vc.path, vc.stack_pixel_m, vc.stack_spacing_m, vc.stack_origin_m, max_bytes);
    if (load_s) *load_s = secondsSince(start);
    return v;
  }
  const VolumeGeometry geometry = syntheticGeometry(vc);
  checkVolumeSize(geometry, max_bytes, config.source_file + ": volume");
  const std::string path = volumeCachePath(config);
  if (fs::exists(path)) {
    Volume cached = readVolumeFile(path, GreyWindow{}, max_bytes);
    if (cached.geometry().size == geometry.size) {
      if (load_s) *load_s = secondsSince(start);
      return cached;
    }
  }
  if (log)
    *log << "usvs: building the B-mode volume (" << geometry.size.x() << "×" << geometry.size.y() << "×"
         << geometry.size.z() << " voxels), cached as " << path << std::endl;
  int last_decile = -1;
  Volume volume = simulateBMode(object, config.ultrasound, geometry, config.seed, [&](double f) {
    const int decile = int(f * 10);
    if (log && decile != last_decile) {
      *log << "usvs: volume " << decile * 10 << " %" << std::endl;
      last_decile = decile;
    }
  });
  if (build_s) *build_s = secondsSince(start);
  std::error_code ec;
  fs::create_directories(vc.cache_dir, ec);
  if (!ec)
    writeVolumeFile(path, volume);
  else if (log)
    *log << "usvs: cannot create the cache folder " << vc.cache_dir << ": " << ec.message() << std::endl;
  return volume;
}

Simulator::Simulator(const Config& config, std::ostream* log)
    : config_(config),
      object_(makeObject(config.object)),
      volume_(obtainVolume(config, object_.get(), log, &build_s_, &load_s_)),
      slicer_(volume_, config.image, config.ultrasound.frame_noise_gray, config.seed) {}

}  // namespace usvs
