#include "usvs/IgtlTeaching.h"

namespace usvs {

bool teachOverIgtl(const Config& config, Controller& controller, IgtlScanner& scanner, IgtlRobot& robot,
                   const BScan& desired, RunResult& stopped, std::ostream& log) {
  const bool on_command = config.servo.teach == TeachKind::on_command;
  Frame frame;
  for (int k = 0;; ++k) {
    if (!scanner.next(frame)) {
      stopped.status = scanner.endStatus();
      stopped.message = scanner.endMessage() + " (before the servo started)";
      robot.stop(k, stopped.status, stopped.message);
      return false;
    }
    if (!desired.pixels.empty()) {
      std::string why;
      if (!controller.teach(desired, frame.wMp, &why)) {
        stopped.status = RunStatus::object_lost;
        stopped.message = "servo.desired_image: no object to learn s* from (" + why + ")";
        robot.stop(k, stopped.status, stopped.message);
        return false;
      }
      log << "usvs: taught s* from servo.desired_image" << std::endl;
      scanner.putBack(frame);
      return true;
    }
    if (controller.taught() && (!on_command || scanner.takeControl("start"))) {
      scanner.putBack(frame);  // the servo's first frame
      return true;
    }
    if (!on_command || scanner.takeControl("teach")) {
      std::string why;
      if (controller.teach(frame.image, frame.wMp, &why)) {
        log << "usvs: taught s* from frame " << k << std::endl;
        robot.report(k, ServoState::taught, frame.wMp);
        if (!on_command) return true;
        continue;
      }
      log << "usvs: cannot learn s* from frame " << k << " (" << why << "); waiting for another teach" << std::endl;
    }
    robot.report(k, controller.taught() ? ServoState::taught : ServoState::teaching, frame.wMp);
  }
}

}  // namespace usvs
