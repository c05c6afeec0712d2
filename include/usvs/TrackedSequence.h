#pragma once
/** \file TrackedSequence.h
 *  A tracked freehand sweep: 2D B-scans, each with the pose of its image in a reference frame,
 *  as PLUS and SlicerIGT record them (sequence metafiles, .seq.mha / .mha). */
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "usvs/VolumeIO.h"

namespace usvs {

/** One frame's tracking: the image-to-reference transform and whether the tracker vouched for it. */
struct TrackedFrame {
  /** rMi: maps the pixel (u, v) — column, row, pixel centres at integers — as the point
   *  (u, v, 0, 1) to reference coordinates [mm] (PLUS's Seq_Frame####_ImageToReferenceTransform). */
  Eigen::Matrix4d rMi = Eigen::Matrix4d::Identity();
  bool valid = false;      ///< a transform is given and its status is OK
  double timestamp_s = 0;  ///< Seq_Frame####_Timestamp (0 when absent)
};

/** The frames of a sweep: frame n's pixel (u, v) is pixels[(n·height + v)·width + u]. */
struct TrackedSequence {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
  std::vector<TrackedFrame> frames;

  const std::uint8_t* frame(std::size_t n) const { return pixels.data() + n * std::size_t(width) * height; }
  std::size_t validFrames() const;
};

/** Reads a PLUS sequence metafile: a 2D+t MetaImage whose header holds, for each frame ####
 *  (4 digits from 0000), Seq_Frame####_<transform>Transform (16 numbers, a row-major 4×4
 *  matrix), Seq_Frame####_<transform>TransformStatus (OK, else the frame is skipped; absent:
 *  OK) and Seq_Frame####_Timestamp. Pixels other than 8-bit unsigned are mapped by \p window.
 *  \param transform the transform's name, "ImageToReference" by default
 *  \throws InputError naming the file (and the field) for what readVolumeFile() refuses, an
 *  unparsable transform (not 16 finite numbers, last row not 0 0 0 1), an image orientation
 *  other than MF, or no frame with a valid transform. */
TrackedSequence readTrackedSequence(const std::string& path, const std::string& transform, const GreyWindow& window,
                                    double max_bytes);

}  // namespace usvs
