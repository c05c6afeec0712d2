#pragma once
/** \file SimulatedProbe.h
 *  The simulated robot: a free-flying vpSimulatorCamera holding the probe, which executes
 *  each command servo.latency_frames frames after it was issued, for one period 1/servo.rate_hz,
 *  and stops at once when told to. */
#include <deque>
#include <memory>

#include "usvs/Config.h"
#include "usvs/ProbeHolder.h"

class vpSimulatorCamera;

namespace usvs {

class SimulatedProbe : public ProbeHolder {
 public:
  SimulatedProbe(const ServoConfig& servo, const Pose& initial);
  ~SimulatedProbe() override;
  /** Issues \p v; moves by the command issued latency_frames ago, for one sampling period. */
  void command(int iteration, const Screw& v, const vpHomogeneousMatrix& wMp) override;
  /** Zero velocity now, and drops the commands still in flight. */
  void stop(int iteration, RunStatus status, const std::string& message) override;
  vpHomogeneousMatrix wMp() const override;
  /** Puts the probe at \p wMp at once (the simulated server's moves between phases). */
  void place(const vpHomogeneousMatrix& wMp);

 private:
  void move(const Screw& v);
  std::unique_ptr<vpSimulatorCamera> robot_;  // visp_robot stays private to the library
  std::deque<Screw> pending_;
};

}  // namespace usvs
