#include "usvs/Simulator.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "usvs/Error.h"
#include "usvs/SpeckleSimulator.h"
#include "usvs/TrackedSequence.h"
#include "usvs/VolumeIO.h"
#include "usvs/VolumeReconstructor.h"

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

/** The cache entry of a reconstructed sequence: keyed by the file (absolute path, size,
 *  modification time) and what the reconstruction depends on. */
std::string sequenceCachePath(const VolumeConfig& vc) {
  std::error_code ec;
  const fs::path file = fs::absolute(vc.path);
  std::ostringstream key;
  key.precision(17);
  key << file.string() << "|" << fs::file_size(file, ec) << "|"
      << fs::last_write_time(file, ec).time_since_epoch().count() << "|" << vc.sequence_transform << "|"
      << vc.sequence_spacing_m.value_or(0) << "|" << vc.window_min.value_or(NAN) << "|" << vc.window_max.value_or(NAN);
  char name[64];
  std::snprintf(name, sizeof name, "sequence_%016llx.mhd", static_cast<unsigned long long>(fnv1a(key.str())));
  return (fs::path(vc.cache_dir) / name).string();
}

/** volume.source sequence: the reconstruction of volume.path, from the cache when it is there. */
Volume reconstructedSequence(const Config& config, std::ostream* log, double* build_s, double* load_s) {
  const VolumeConfig& vc = config.volume;
  const double max_bytes = vc.max_memory_mb * 1048576.0;
  const auto start = std::chrono::steady_clock::now();
  const std::string path = sequenceCachePath(vc);
  if (fs::exists(path)) {
    Volume cached = readVolumeFile(path, GreyWindow{}, max_bytes);
    if (load_s) *load_s = secondsSince(start);
    return cached;
  }
  const TrackedSequence seq =
      readTrackedSequence(vc.path, vc.sequence_transform, GreyWindow{vc.window_min, vc.window_max}, max_bytes);
  ReconstructionOptions options;
  options.spacing_m = vc.sequence_spacing_m;
  options.max_bytes = max_bytes;
  ReconstructionReport report;
  Volume volume = reconstructVolume(seq, options, vc.path, &report);
  if (build_s) *build_s = secondsSince(start);
  if (log) *log << "usvs: " << vc.path << ": " << reconstructionSummary(volume.geometry(), report) << std::endl;
  std::error_code ec;
  fs::create_directories(vc.cache_dir, ec);
  if (!ec) {
    writeVolumeFile(path, volume);
    if (log) *log << "usvs: cached as " << path << std::endl;
  } else if (log) {
    *log << "usvs: cannot create the cache folder " << vc.cache_dir << ": " << ec.message() << std::endl;
  }
  return volume;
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
  if (vc.source == VolumeSource::sequence) return reconstructedSequence(config, log, build_s, load_s);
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
