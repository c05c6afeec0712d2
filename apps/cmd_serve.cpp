// usvs serve: the simulator as an OpenIGTLink server, a simulated scanner on a simulated robot
// (../shared/contract.md, "OpenIGTLink"; docs/igtl.md): it shows probe.desired and sends
// teach, goes to probe.initial and sends start once the client reports taught, then executes
// each command it receives and sends the B-scan there; one JSON object on stdout when it stops:
// the frames answered and their round trips (IMAGE sent to command received, median and p99).
#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "usvs/Error.h"
#include "usvs/IgtlConnection.h"
#include "usvs/IgtlImage.h"
#include "usvs/SimulatedProbe.h"
#include "usvs/Simulator.h"
#include "usvs/StageTimer.h"

namespace usvs::app {
namespace {

constexpr double kAcceptTimeoutS = 60;  ///< for the client to connect
constexpr double kReplyTimeoutS = 30;   ///< for the client's answer to a frame
constexpr int kMaxTeachingFrames = 50;  ///< frames shown at probe.desired before giving up

/** The server's side of one run; returns the exit status. The robot is the in-process run's
 *  (SimulatedProbe: each command's v executed for one period, servo.latency_frames periods
 *  late); \p round_trip_ms gets, per frame, the time from its IMAGE sent to the command for it
 *  received [ms]. */
int serveOne(const Config& config, Simulator& simulator, IgtlConnection& client, bool realtime,
             std::vector<double>& round_trip_ms) {
  using Clock = std::chrono::steady_clock;
  const double dt = 1.0 / config.servo.rate_hz;
  const vpHomogeneousMatrix tMp = config.igtl.image_to_probe.matrix();
  SimulatedProbe robot(config.servo, config.probe.desired);
  BScan image(config.image);
  int k = 0;
  const auto start = Clock::now();
  auto sent_at = start;
  auto sendFrame = [&] {
    if (realtime) std::this_thread::sleep_until(start + std::chrono::duration<double>(k * dt));
    const vpHomogeneousMatrix wMp = robot.wMp();
    simulator.slicer().acquire(wMp, image);
    const double timestamp_s = 1.0 + k * dt;  // the simulated clock; 0 would read as "no time stamp"
    ++k;
    sent_at = Clock::now();
    return client.sendImage(config.igtl.image_device, image, imageMatrixOfProbe(wMp, config.image, tMp), timestamp_s);
  };
  bool servoing = false, sent = client.sendString(config.igtl.control_device, "teach") && sendFrame();
  int teaching_frames = 1;
  while (sent) {
    IgtlMessage m;
    std::string why;
    const IgtlReceive r = client.receive(m, kReplyTimeoutS, &why);
    if (r == IgtlReceive::timeout || r == IgtlReceive::bad_message) {
      std::cerr << "usvs: " << (r == IgtlReceive::timeout ? "no answer from the client" : why) << std::endl;
      return 1;
    }
    if (r == IgtlReceive::closed) break;
    if (m.kind == IgtlMessage::Kind::string && sameDevice(m.device, "UsvsStatus")) {
      std::cerr << "usvs: the client stopped: " << m.text << std::endl;
      return 0;
    }
    if (m.kind != IgtlMessage::Kind::string || !sameDevice(m.device, config.igtl.command_device)) continue;
    round_trip_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - sent_at).count());
    const nlohmann::json command = nlohmann::json::parse(m.text, nullptr, false);
    const std::string state = command.is_object() ? command.value("state", "") : "";
    if (state == "teaching" && !servoing) {
      if (++teaching_frames > kMaxTeachingFrames) {
        std::cerr << "usvs: the client learned nothing from " << kMaxTeachingFrames << " frames" << std::endl;
        return 1;
      }
      sent = sendFrame();
    } else if (state == "taught" && !servoing) {
      servoing = true;
      robot.place(config.probe.initial.matrix());
      sent = client.sendString(config.igtl.control_device, "start") && sendFrame();
    } else if (state == "servoing") {
      const auto v = command.value("v", std::vector<double>{});
      if (v.size() != 6) {
        std::cerr << "usvs: a command without its six velocities: " << m.text << std::endl;
        return 1;
      }
      robot.command(command.value("iteration", 0), Eigen::Map<const Screw>(v.data()), robot.wMp());
      sent = sendFrame();
    }
  }
  std::cerr << "usvs: connection_lost: the client left before reporting its status" << std::endl;
  return 1;
}

}  // namespace

void addServeCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "serve",
      "the simulator as an OpenIGTLink server for `usvs run --igtl`: a simulated scanner on a simulated robot; "
      "exit 0 when the client reported its status, 1 when it did not");
  auto options = std::make_shared<ConfigOptions>();
  auto port = std::make_shared<int>(18944);
  auto realtime = std::make_shared<bool>(false);
  options->add(*cmd);
  cmd->add_option("--port", *port, "TCP port to listen on (default 18944, OpenIGTLink's)")->check(CLI::Range(1, 65535));
  cmd->add_flag("--realtime", *realtime,
                "pace the frames at servo.rate_hz of wall time (default: lock-step, the next frame after the "
                "command for the last one, so that runs repeat exactly)");
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      Simulator simulator(config, &std::cerr);
      std::unique_ptr<IgtlServer> server;
      try {
        server = std::make_unique<IgtlServer>(*port);
      } catch (const std::runtime_error& e) {
        throw InputError("--port " + std::to_string(*port), "a free TCP port", e.what());
      }
      std::cerr << "usvs: serving on port " << *port << std::endl;
      const std::unique_ptr<IgtlConnection> client = server->accept(kAcceptTimeoutS);
      if (!client) {
        std::cerr << "usvs: connection_lost: no client within " << kAcceptTimeoutS << " s" << std::endl;
        return 1;
      }
      std::vector<double> round_trip_ms;
      const int status = serveOne(config, simulator, *client, *realtime, round_trip_ms);
      const nlohmann::json timing = {
          {"frames", round_trip_ms.size()},
          {"round_trip_ms", {{"median", quantile(round_trip_ms, 0.5)}, {"p99", quantile(round_trip_ms, 0.99)}}}};
      std::cout << timing.dump() << std::endl;
      return status;
    };
  });
}

}  // namespace usvs::app
