#pragma once
/** \file StillProbe.h
 *  A probe holder that does not move (`usvs replay`): the probe is wherever the recorded
 *  frames were taken. Each command the controller would have sent is written to a CSV file
 *  (commands.csv: iter, vx, vy, vz, wx, wy, wz [m/s, rad/s], probe frame), flushed per row. */
#include <fstream>
#include <string>

#include "usvs/ProbeHolder.h"

namespace usvs {

class StillProbe : public ProbeHolder {
 public:
  /** \throws std::runtime_error when \p commands_csv cannot be written */
  explicit StillProbe(const std::string& commands_csv);
  /** Writes the command; the probe stays at \p wMp, the frame's pose. */
  void command(int iteration, const Screw& v, const vpHomogeneousMatrix& wMp) override;
  void stop(int iteration, RunStatus status, const std::string& message) override;
  vpHomogeneousMatrix wMp() const override { return wMp_; }

 private:
  std::ofstream out_;
  vpHomogeneousMatrix wMp_;
};

}  // namespace usvs
