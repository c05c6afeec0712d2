#pragma once
/** \file Simulator.h
 *  The simulated world of a run: the B-mode volume (synthetic and cached on disk, or
 *  loaded from files), the true object behind it, and the virtual probe that slices it. */
#include <memory>
#include <ostream>
#include <string>

#include "usvs/Config.h"
#include "usvs/ObjectShape.h"
#include "usvs/Slicer.h"
#include "usvs/Volume.h"

namespace usvs {

/** Path of the cached synthetic volume of \p config: cache_dir/volume_<hash of its
 *  parameters>.mhd. Equal parameters, equal path. */
std::string volumeCachePath(const Config& config);

/** The volume of the config. A synthetic one is loaded from the cache when present and
 *  else built (with progress on \p log) and cached; volumes from files are read.
 *  \param build_s, load_s set to the build and load wall times [s] (0 for the step not taken)
 *  \throws InputError for bad files, or a volume over volume.max_memory_mb. */
Volume obtainVolume(const Config& config, const ObjectShape* object, std::ostream* log, double* build_s = nullptr,
                    double* load_s = nullptr);

/** Everything the probe sees. Ground truth (the object) exists for synthetic volumes only. */
class Simulator {
 public:
  /** \param log where progress of long steps goes (null: silent) */
  Simulator(const Config& config, std::ostream* log);

  const Volume& volume() const { return volume_; }
  /** The true object, or null when the volume comes from files. */
  const ObjectShape* object() const {
    return config_.volume.source == VolumeSource::synthetic ? object_.get() : nullptr;
  }
  Slicer& slicer() { return slicer_; }
  double volumeBuildSeconds() const { return build_s_; }
  double volumeLoadSeconds() const { return load_s_; }

 private:
  Config config_;
  std::unique_ptr<ObjectShape> object_;
  double build_s_ = 0, load_s_ = 0;
  Volume volume_;
  Slicer slicer_;
};

}  // namespace usvs
