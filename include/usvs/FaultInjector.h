#pragma once
/** \file FaultInjector.h
 *  Acquisition faults for robustness tests (config key faults): dropped frames (black or
 *  frozen) and an acoustic shadow band sweeping across the image. The loop is not told:
 *  it must detect them from the images. */
#include "usvs/BScan.h"
#include "usvs/Config.h"

namespace usvs {

/** Applies the faults of a FaultConfig to the frames of a run, in order. */
class FaultInjector {
 public:
  /** \param dynamic_range_db the log compression of the grey levels, to turn shadow_db into grey levels
   *  \param rate_hz the frame rate, to move the shadow band */
  FaultInjector(const FaultConfig& config, double dynamic_range_db, double rate_hz);

  /** Whether any fault is configured. */
  bool active() const;
  /** Frame \p k is lost when k ≥ drop_period and k mod drop_period < drop_burst. */
  bool dropped(int k) const;
  /** Applies frame \p k's faults to \p image in place (the frame just acquired). */
  void apply(int k, BScan& image);

 private:
  FaultConfig config_;
  double gray_per_db_;
  double dt_;
  BScan delivered_;  ///< the last frame handed on, what a frozen frame repeats
};

}  // namespace usvs
