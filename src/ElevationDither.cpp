#include "usvs/ElevationDither.h"

#include <cmath>

namespace usvs {

ElevationDither::ElevationDither(const OnlineModelConfig& config, double dt)
    : amplitude_m_(config.excitation_m), frequency_hz_(config.excitation_hz), dt_(dt) {}

double ElevationDither::next(double a, double border_px) {
  if (frames_ == kReferenceFrame && !decided_) a0_ = a;
  if (!decided_ && frames_ == kDecisionFrames) {
    decided_ = true;
    const bool grows = a > a0_, grow = border_px >= kBorderMarginPx;
    if (grows != grow) {
      side_ = -1.0;
      frames_ = 0;
    }
  }
  const double omega = 2 * M_PI * frequency_hz_;
  return side_ * amplitude_m_ * omega * std::sin(omega * dt_ * frames_++);
}

}  // namespace usvs
