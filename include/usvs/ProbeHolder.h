#pragma once
/** \file ProbeHolder.h
 *  Where the controller's commands go (a driver): the simulated robot, an OpenIGTLink robot
 *  bridge. */
#include <string>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

#include "usvs/Controller.h"

namespace usvs {

/** What holds the probe and moves it. */
class ProbeHolder {
 public:
  virtual ~ProbeHolder() = default;
  /** Moves the probe at the screw \p v [m/s, rad/s] (probe frame) for one control period; the
   *  command of frame \p iteration, taken at \p wMp. */
  virtual void command(int iteration, const Screw& v, const vpHomogeneousMatrix& wMp) = 0;
  /** Zero velocity now, commands in flight dropped; the run ended with \p status. Called once,
   *  last. */
  virtual void stop(int iteration, RunStatus status, const std::string& message) = 0;
  /** The probe pose after the last command, as far as the holder knows it (a robot bridge:
   *  the pose of the last frame). */
  virtual vpHomogeneousMatrix wMp() const = 0;
};

}  // namespace usvs
