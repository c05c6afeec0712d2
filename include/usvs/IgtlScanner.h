#pragma once
/** \file IgtlScanner.h
 *  The frames of an OpenIGTLink server (PLUS Server, 3D Slicer, `usvs serve`) as an
 *  ImageSource: IMAGE messages of igtl.image_device, their pose from the IMAGE matrix and the
 *  calibration igtl.image_to_probe (IgtlImage.h), or from the last TRANSFORM of
 *  igtl.pose_device when igtl.pose_source is transform; the STRING messages of
 *  igtl.control_device (teach, start) kept for the teaching. Messages of other devices and
 *  types are read and ignored. The run ends stale_frame when no frame comes within
 *  igtl.max_frame_age_ms, connection_lost when the connection closes, bad_message for a
 *  malformed message, an unsupported header version or an IMAGE of another geometry than the
 *  config's image section. */
#include <chrono>
#include <optional>
#include <set>
#include <string>

#include "usvs/Config.h"
#include "usvs/IgtlConnection.h"
#include "usvs/ImageSource.h"

namespace usvs {

class IgtlScanner : public ImageSource {
 public:
  /** \param connection the server's (must outlive the scanner) */
  IgtlScanner(const Config& config, IgtlConnection& connection);
  bool next(Frame& frame) override;
  double now_s() const override;
  RunStatus endStatus() const override { return end_; }
  std::string endMessage() const override { return end_message_; }

  /** Whether the control word \p word (teach, start) came before the last frame; forgets it. */
  bool takeControl(const std::string& word);
  /** Gives \p frame back: the next next() returns it again. */
  void putBack(const Frame& frame) { held_ = frame; }

 private:
  Config config_;
  IgtlConnection& connection_;
  std::chrono::steady_clock::time_point epoch_ = std::chrono::steady_clock::now();
  std::optional<vpHomogeneousMatrix> pose_;  ///< the last TRANSFORM of pose_device
  std::set<std::string> controls_;
  std::optional<Frame> held_;
  RunStatus end_ = RunStatus::running;
  std::string end_message_;
};

}  // namespace usvs
