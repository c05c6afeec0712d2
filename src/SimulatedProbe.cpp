#include "usvs/SimulatedProbe.h"

#include <algorithm>

#include <visp3/robot/vpSimulatorCamera.h>

#include "usvs/Pose.h"

namespace usvs {

SimulatedProbe::SimulatedProbe(const ServoConfig& servo, const Pose& initial)
    : robot_(std::make_unique<vpSimulatorCamera>()), pending_(servo.latency_frames, Screw::Zero()) {
  robot_->setSamplingTime(1.0 / servo.rate_hz);
  robot_->setMaxTranslationVelocity(servo.max_linear_speed_m_s);
  robot_->setMaxRotationVelocity(servo.max_angular_speed_rad_s);
  robot_->setPosition(initial.matrix());
}

SimulatedProbe::~SimulatedProbe() = default;

vpHomogeneousMatrix SimulatedProbe::wMp() const { return robot_->getPosition(); }

void SimulatedProbe::place(const vpHomogeneousMatrix& wMp) { robot_->setPosition(wMp); }

void SimulatedProbe::command(int, const Screw& v, const vpHomogeneousMatrix&) {
  pending_.push_back(v);
  move(pending_.front());
  pending_.pop_front();
}

void SimulatedProbe::stop(int, RunStatus, const std::string&) {
  std::fill(pending_.begin(), pending_.end(), Screw::Zero());
  move(Screw::Zero());
}

void SimulatedProbe::move(const Screw& v) { robot_->setVelocity(vpRobot::CAMERA_FRAME, toColVector(v)); }

}  // namespace usvs
