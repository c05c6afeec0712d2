#pragma once
/** \file IgtlRobot.h
 *  The commands of a run over OpenIGTLink as a ProbeHolder (../shared/contract.md,
 *  "OpenIGTLink"; docs/igtl.md): per frame, the target pose one control period ahead,
 *  wMp · exp(v / servo.rate_hz), as a TRANSFORM of igtl.target_device, then the JSON
 *  {"iteration", "state", "v", "status"} as a STRING of igtl.command_device; when the run
 *  stops, a zero command (target = the last measured pose, state stopped) and the status as a
 *  STATUS and a STRING of UsvsStatus. */
#include <string>

#include "usvs/Config.h"
#include "usvs/IgtlConnection.h"
#include "usvs/ProbeHolder.h"

namespace usvs {

/** The `state` of the command JSON. */
enum class ServoState { teaching, taught, servoing, stopped };
const char* toString(ServoState state);

/** The OpenIGTLink STATUS code of a run status: 1 (OK) for converged, 7 (time out) for
 *  stale_frame and connection_lost, 2 (unknown error) otherwise. */
int igtlStatusCode(RunStatus status);

class IgtlRobot : public ProbeHolder {
 public:
  /** \param connection where the commands go (must outlive the holder) */
  IgtlRobot(const Config& config, IgtlConnection& connection);
  void command(int iteration, const Screw& v, const vpHomogeneousMatrix& wMp) override;
  void stop(int iteration, RunStatus status, const std::string& message) override;
  /** The pose of the last frame commanded. */
  vpHomogeneousMatrix wMp() const override { return wMp_; }
  /** A zero command for a frame of the teaching, taken at \p wMp. */
  void report(int iteration, ServoState state, const vpHomogeneousMatrix& wMp);

 private:
  void send(int iteration, ServoState state, const Screw& v, RunStatus status);

  IgtlConfig igtl_;
  double dt_;
  IgtlConnection& connection_;
  vpHomogeneousMatrix wMp_;
};

}  // namespace usvs
