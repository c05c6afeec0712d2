#pragma once
/** \file SimulatedProbe.h
 *  The simulated robot: a free-flying probe, which executes each command servo.latency_frames
 *  frames after it was issued, for one period dt = 1/servo.rate_hz, and stops at once when told to:
 *    wMp ← wMp · exp(v dt),  v the probe-frame velocity screw (vpExponentialMap::direct),
 *  the integration of ViSP's vpSimulatorCamera in its camera frame. The commands arrive saturated
 *  (Controller::saturate), so the camera's per-axis saturation has nothing to add, and
 *  visp_robot, which loads 265 shared libraries (its viewers' Coin, Qt and GStreamer), stays out
 *  of every usvs process (docs/development.md). */
#include <deque>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "usvs/Config.h"
#include "usvs/ProbeHolder.h"

namespace usvs {

class SimulatedProbe : public ProbeHolder {
 public:
  SimulatedProbe(const ServoConfig& servo, const Pose& initial);
  /** Issues \p v; moves by the command issued latency_frames ago, for one sampling period. */
  void command(int iteration, const Screw& v, const vpHomogeneousMatrix& wMp) override;
  /** Zero velocity now, and drops the commands still in flight. */
  void stop(int iteration, RunStatus status, const std::string& message) override;
  vpHomogeneousMatrix wMp() const override;
  /** Puts the probe at \p wMp at once (the simulated server's moves between phases). */
  void place(const vpHomogeneousMatrix& wMp);

 private:
  void move(const Screw& v);
  double dt_;  ///< the sampling period 1/servo.rate_hz [s]
  vpHomogeneousMatrix wMp_;
  std::deque<Screw> pending_;
};

}  // namespace usvs
