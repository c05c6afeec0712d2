#include "usvs/IgtlRobot.h"

#include <visp3/core/vpExponentialMap.h>
#include <nlohmann/json.hpp>

#include "usvs/Pose.h"

namespace usvs {

const char* toString(ServoState state) {
  switch (state) {
    case ServoState::teaching: return "teaching";
    case ServoState::taught: return "taught";
    case ServoState::servoing: return "servoing";
    case ServoState::stopped: return "stopped";
  }
  return "unknown";
}

int igtlStatusCode(RunStatus status) {
  switch (status) {
    case RunStatus::converged: return 1;
    case RunStatus::stale_frame:
    case RunStatus::connection_lost: return 7;
    default: return 2;
  }
}

IgtlRobot::IgtlRobot(const Config& config, IgtlConnection& connection)
    : igtl_(config.igtl), dt_(1.0 / config.servo.rate_hz), connection_(connection) {}

void IgtlRobot::send(int iteration, ServoState state, const Screw& v, RunStatus status) {
  const vpHomogeneousMatrix target = wMp_ * vpExponentialMap::direct(toColVector(v), dt_);
  nlohmann::json j;
  j["iteration"] = iteration;
  j["state"] = toString(state);
  j["v"] = std::vector<double>(v.data(), v.data() + 6);
  j["status"] = toString(status);
  connection_.sendTransform(igtl_.target_device, target, 0);
  connection_.sendString(igtl_.command_device, j.dump());
}

void IgtlRobot::command(int iteration, const Screw& v, const vpHomogeneousMatrix& wMp) {
  wMp_ = wMp;
  send(iteration, ServoState::servoing, v, RunStatus::running);
}

void IgtlRobot::report(int iteration, ServoState state, const vpHomogeneousMatrix& wMp) {
  wMp_ = wMp;
  send(iteration, state, Screw::Zero(), RunStatus::running);
}

void IgtlRobot::stop(int iteration, RunStatus status, const std::string& message) {
  send(iteration, ServoState::stopped, Screw::Zero(), status);
  connection_.sendStatus("UsvsStatus", igtlStatusCode(status), toString(status), message);
  connection_.sendString("UsvsStatus", toString(status));
}

}  // namespace usvs
