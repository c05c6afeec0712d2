#include "usvs/SimulatedScanner.h"

namespace usvs {

SimulatedScanner::SimulatedScanner(const Config& config, Slicer& slicer, const ProbeHolder& probe)
    : slicer_(slicer),
      probe_(probe),
      faults_(config.faults, config.ultrasound.dynamic_range_db, config.servo.rate_hz),
      dt_(1.0 / config.servo.rate_hz),
      noisy_(config.ultrasound.frame_noise_gray > 0) {}

bool SimulatedScanner::next(Frame& frame) {
  frame.wMp = probe_.wMp();
  slicer_.acquire(frame.wMp, frame.image);
  faults_.apply(k_, frame.image);
  frame.time_s = frame.received_s = now_s_ = k_ * dt_;
  frame.always_new = noisy_;
  ++k_;
  return true;
}

}  // namespace usvs
