#include "usvs/SimulatedProbe.h"

#include <algorithm>

#include <visp3/core/vpExponentialMap.h>

#include "usvs/Pose.h"

namespace usvs {

SimulatedProbe::SimulatedProbe(const ServoConfig& servo, const Pose& initial)
    : dt_(1.0 / servo.rate_hz), wMp_(initial.matrix()), pending_(servo.latency_frames, Screw::Zero()) {}

vpHomogeneousMatrix SimulatedProbe::wMp() const { return wMp_; }

void SimulatedProbe::place(const vpHomogeneousMatrix& wMp) { wMp_ = wMp; }

void SimulatedProbe::command(int, const Screw& v, const vpHomogeneousMatrix&) {
  pending_.push_back(v);
  move(pending_.front());
  pending_.pop_front();
}

void SimulatedProbe::stop(int, RunStatus, const std::string&) {
  std::fill(pending_.begin(), pending_.end(), Screw::Zero());
  move(Screw::Zero());
}

void SimulatedProbe::move(const Screw& v) { wMp_ = wMp_ * vpExponentialMap::direct(toColVector(v), dt_); }

}  // namespace usvs
