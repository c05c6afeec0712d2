#include "usvs/IgtlScanner.h"

#include <cmath>

#include "usvs/IgtlImage.h"

namespace usvs {

IgtlScanner::IgtlScanner(const Config& config, IgtlConnection& connection) : config_(config), connection_(connection) {}

double IgtlScanner::now_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch_).count();
}

bool IgtlScanner::takeControl(const std::string& word) { return controls_.erase(word) > 0; }

bool IgtlScanner::next(Frame& frame) {
  if (held_) {
    frame = std::move(*held_);
    held_.reset();
    return true;
  }
  if (end_ != RunStatus::running) return false;
  const double wait_s = config_.igtl.max_frame_age_s;
  for (;;) {
    IgtlMessage m;
    std::string why;
    switch (connection_.receive(m, wait_s, &why)) {
      case IgtlReceive::ok: break;
      case IgtlReceive::timeout:
        end_ = RunStatus::stale_frame;
        end_message_ = "no frame for " + std::to_string(1e3 * wait_s) + " ms (igtl.max_frame_age_ms)";
        return false;
      case IgtlReceive::closed:
        end_ = RunStatus::connection_lost;
        end_message_ = "the OpenIGTLink server closed the connection";
        return false;
      case IgtlReceive::bad_message:
        end_ = RunStatus::bad_message;
        end_message_ = "a bad OpenIGTLink message: " + why;
        return false;
    }
    if (m.kind == IgtlMessage::Kind::string && sameDevice(m.device, config_.igtl.control_device)) {
      controls_.insert(m.text);
    } else if (m.kind == IgtlMessage::Kind::transform && sameDevice(m.device, config_.igtl.pose_device)) {
      pose_ = m.matrix;
    } else if (m.kind == IgtlMessage::Kind::image && sameDevice(m.device, config_.igtl.image_device)) {
      const ImageGeometry& g = m.image.geometry;  // its pixel size went through a float in mm
      if (g.width != config_.image.width || g.height != config_.image.height ||
          std::abs(g.pixel_m - config_.image.pixel_m) > 1e-6 * config_.image.pixel_m) {
        end_ = RunStatus::bad_message;
        end_message_ = "an IMAGE of " + std::to_string(m.image.geometry.width) + "×" +
                       std::to_string(m.image.geometry.height) + " pixels of " +
                       std::to_string(1e3 * m.image.geometry.pixel_m) +
                       " mm, not the config's image section (width_px, height_px, pixel_mm)";
        return false;
      }
      if (config_.igtl.pose_source == PoseSource::transform) {
        if (!pose_) continue;  // no probe pose yet: the frame cannot be used
        frame.wMp = *pose_;
      } else {
        frame.wMp = probePoseOfImage(m.matrix, config_.image, config_.igtl.image_to_probe.matrix());
      }
      frame.image = BScan(m.image.pixels, config_.image);
      frame.time_s = m.timestamp_s;
      frame.received_s = now_s();
      frame.always_new = true;  // a real scanner's noise, and a simulated one's with frame_noise_gray
      return true;
    }
  }
}

}  // namespace usvs
