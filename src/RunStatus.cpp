#include "usvs/RunStatus.h"

namespace usvs {

const char* toString(RunStatus status) {
  switch (status) {
    case RunStatus::running: return "running";
    case RunStatus::frames_dropped: return "frames_dropped";
    case RunStatus::converged: return "converged";
    case RunStatus::max_iterations: return "max_iterations";
    case RunStatus::object_lost: return "object_lost";
    case RunStatus::numerical_failure: return "numerical_failure";
    case RunStatus::stale_frame: return "stale_frame";
    case RunStatus::connection_lost: return "connection_lost";
    case RunStatus::bad_message: return "bad_message";
    case RunStatus::end_of_sequence: return "end_of_sequence";
    case RunStatus::plane_not_found: return "plane_not_found";
  }
  return "unknown";
}

bool stopsAtOnce(RunStatus status) {
  return status != RunStatus::running && status != RunStatus::converged && status != RunStatus::max_iterations;
}

}  // namespace usvs
