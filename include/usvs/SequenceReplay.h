#pragma once
/** \file SequenceReplay.h
 *  A recorded tracked sweep (TrackedSequence.h) as an ImageSource: its frames one by one, in
 *  order, those whose transform status is not OK skipped, each with the probe pose of its
 *  image-to-reference transform; the replay ends end_of_sequence after the last frame.
 *
 *  The frames. A frame's rMi maps the pixel (u, v) as (u, v, 0, 1) to the reference frame
 *  [mm]: its first two columns a_u, a_v are the reference directions of a column and a row step,
 *  of length the pixel size, its last column t the position of pixel (0, 0). The probe frame of
 *  method.md puts pixel (u, v) at x = (u − u0)·s, y = v·s, z = 0 (origin at the top centre,
 *  u0 = (W − 1)/2, s the pixel size [m]); with the reference frame as the world frame (mm → m):
 *
 *      s = 1e-3 · |a_u|,   wRp = [a_u/|a_u|, a_v/|a_v|, a_u/|a_u| × a_v/|a_v|],
 *      wtp = 1e-3 · (t + u0 · a_u)                                           [m]
 *
 *  rMi's third column (PLUS leaves a spacing or zero there) is not used: z = x × y. */
#include <cstddef>
#include <string>

#include <visp3/core/vpHomogeneousMatrix.h>
#include <Eigen/Core>

#include "usvs/ImageGeometry.h"
#include "usvs/ImageSource.h"
#include "usvs/TrackedSequence.h"

namespace usvs {

/** wMp [m] of the image-to-reference transform \p rMi [mm] of an image \p width pixels wide
 *  (the closed form above). */
vpHomogeneousMatrix probePoseOfImageToReference(const Eigen::Matrix4d& rMi, int width);

class SequenceReplay : public ImageSource {
 public:
  /** \param source the sequence's file, named in errors
   *  \param frame_period_s the time between frames [s] when the sequence has no time stamps
   *  \throws InputError naming \p source and the frame's transform when a valid frame's pixels
   *  are not square (column and row steps differ by more than 0.1 %), its axes not orthogonal,
   *  or its pixel size not the first valid frame's (within 0.1 %); or when no frame is valid. */
  SequenceReplay(TrackedSequence sequence, const std::string& source, double frame_period_s);

  /** The frames' geometry: the sequence's size, the pixel size of its transforms. */
  const ImageGeometry& geometry() const { return geometry_; }
  /** Hands out the next frame with a valid transform: its pixels, pose (probe frame, m), time
   *  stamp (Seq_Frame####_Timestamp, or n · frame_period_s for frame n when every time stamp is
   *  zero), received at that time; not marked always_new (a repeated frame at an unchanged pose
   *  is the tracker's, not a frozen scanner's). */
  bool next(Frame& frame) override;
  /** The replay's clock: the time stamp of the frame last handed out [s]. */
  double now_s() const override { return now_s_; }
  RunStatus endStatus() const override;
  std::string endMessage() const override;
  /** Back to the first frame. */
  void rewind();

  std::size_t frameCount() const { return sequence_.frames.size(); }
  std::size_t validFrames() const { return valid_; }
  /** Frames skipped so far (transform status not OK). */
  std::size_t skippedFrames() const { return skipped_; }

 private:
  TrackedSequence sequence_;
  ImageGeometry geometry_;
  double frame_period_s_;
  bool timestamps_ = false;  ///< the sequence has time stamps (not all zero)
  std::size_t valid_ = 0, next_ = 0, skipped_ = 0;
  double now_s_ = 0;
};

}  // namespace usvs
