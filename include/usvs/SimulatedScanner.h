#pragma once
/** \file SimulatedScanner.h
 *  The simulated scanner of a run: the B-scan of the simulator's volume at the simulated
 *  probe's pose, with the configured acquisition faults, one frame per control period on a
 *  simulated clock (frame k at t = k / servo.rate_hz, received and processed at once). */
#include "usvs/Config.h"
#include "usvs/FaultInjector.h"
#include "usvs/ImageSource.h"
#include "usvs/ProbeHolder.h"
#include "usvs/Slicer.h"

namespace usvs {

class SimulatedScanner : public ImageSource {
 public:
  /** \param slicer the simulator's probe, \p probe what holds it (both must outlive the scanner) */
  SimulatedScanner(const Config& config, Slicer& slicer, const ProbeHolder& probe);
  bool next(Frame& frame) override;
  double now_s() const override { return now_s_; }

 private:
  Slicer& slicer_;
  const ProbeHolder& probe_;
  FaultInjector faults_;
  double dt_;
  bool noisy_;  ///< ultrasound.frame_noise_gray > 0: every frame is new
  int k_ = 0;
  double now_s_ = 0;
};

}  // namespace usvs
