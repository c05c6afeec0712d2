#pragma once
/** \file IgtlTeaching.h
 *  Teaching by showing over OpenIGTLink (docs/igtl.md draws the sequence). With servo.teach
 *  on_command, every frame is answered with a zero command (state teaching) until the server's
 *  `teach`: s* is learned from the next frame (state taught; a frame without the object leaves
 *  the state teaching, and the server may send `teach` again); after `start` the servo begins
 *  with the next frame. With servo.teach first_frame, s* is learned from the first frame and
 *  the servo begins with the one after. With a saved desired B-scan (servo.desired_image), s*
 *  is learned from it (L* at the first frame's pose) and the servo begins with the first frame. */
#include <ostream>

#include "usvs/Config.h"
#include "usvs/Controller.h"
#include "usvs/IgtlRobot.h"
#include "usvs/IgtlScanner.h"
#include "usvs/ServoSession.h"

namespace usvs {

/** Teaches \p controller from the frames of \p scanner (or from \p desired when it has pixels),
 *  answering each through \p robot, until the servo may start. \returns false when the
 *  connection ended first, or \p desired shows no object: \p stopped then holds the status (the
 *  robot told), and \p log says what went on. */
bool teachOverIgtl(const Config& config, Controller& controller, IgtlScanner& scanner, IgtlRobot& robot,
                   const BScan& desired, RunResult& stopped, std::ostream& log);

}  // namespace usvs
