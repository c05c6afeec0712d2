#pragma once
/** \file RunStatus.h
 *  The state of a servo run, as summary.json, the OpenIGTLink status and the exit status
 *  report it. */

namespace usvs {

/** The state of a run: running until a stop condition, then why it stopped. */
enum class RunStatus {
  running,            ///< no stop condition yet
  converged,          ///< every feature within tolerance for hold_frames frames
  max_iterations,     ///< servo.max_iterations frames without converging
  object_lost,        ///< the contour failed or the object left the image: zero velocity sent
  numerical_failure,  ///< the control law gave a non-finite velocity: zero velocity sent
  frames_dropped,     ///< more than servo.max_held_frames consecutive black or frozen frames
  stale_frame,        ///< a frame older than igtl.max_frame_age_ms (local receive time): zero velocity sent
  connection_lost,    ///< the OpenIGTLink connection closed or could not be made
  bad_message,        ///< a malformed OpenIGTLink message or an unsupported header version
  end_of_sequence,    ///< a replayed sequence has no frame left (`usvs replay`): its normal end
  plane_not_found,    ///< servo.plane_search: the five features converged, but no pose along their free motion
                      ///< gave a B-scan like the taught one
};
const char* toString(RunStatus status);

/** Whether \p status stops the probe at once (zero velocity, commands in flight dropped): every
 *  stop but converged and max_iterations, whose last command is still sent. */
bool stopsAtOnce(RunStatus status);

}  // namespace usvs
