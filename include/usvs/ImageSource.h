#pragma once
/** \file ImageSource.h
 *  Where the controller's frames come from (a driver): the simulator, an OpenIGTLink
 *  server, a recorded sequence. */
#include <string>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "usvs/BScan.h"
#include "usvs/RunStatus.h"

namespace usvs {

/** One tracked B-scan. */
struct Frame {
  BScan image;
  vpHomogeneousMatrix wMp;  ///< the probe pose in the world (reference) frame when the image was taken [m]
  double time_s = 0;        ///< acquisition time stamp, on the source's clock [s]: orders the frames
  double received_s = 0;    ///< when it was received, on the local clock [s]: ages the frame
  /** The source's frames differ even when the probe stands still (a scanner's acquisition
   *  noise), so that an unchanged frame is frozen. */
  bool always_new = true;
};

/** A source of tracked B-scans. */
class ImageSource {
 public:
  virtual ~ImageSource() = default;
  /** Waits for the next frame and writes it into \p frame (its buffers reused).
   *  \returns false when no frame will come: endStatus() and endMessage() say why */
  virtual bool next(Frame& frame) = 0;
  /** The local clock [s] that Frame::received_s is read on. */
  virtual double now_s() const = 0;
  /** Why next() returned false (running while it has not). */
  virtual RunStatus endStatus() const { return RunStatus::running; }
  virtual std::string endMessage() const { return {}; }
};

}  // namespace usvs
