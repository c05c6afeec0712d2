#pragma once
/** \file VolumeReconstructor.h
 *  A regular volume from a tracked freehand sweep, as PLUS's volume reconstructor makes it:
 *  every pixel of every valid frame is splatted into the grid along its transform, the
 *  accumulated values are normalised by their weights, and the gaps the sweep left between
 *  frames are filled from their neighbours. */
#include <cstddef>
#include <optional>
#include <string>

#include "usvs/TrackedSequence.h"
#include "usvs/Volume.h"

namespace usvs {

/** How a pixel is spread over the grid: onto its nearest voxel (weight 1), or onto the 8
 *  voxels around it with trilinear weights. */
enum class SplatKind { nearest, trilinear };

struct ReconstructionOptions {
  std::optional<double> spacing_m;  ///< voxel size [m]; unset: the frames' median pixel size
  SplatKind splat = SplatKind::trilinear;
  /** Gaps narrower than 2·fill_radius + 1 voxels inside the sweep are filled (the sweep's
   *  region is the splatted voxels closed by a cube of that side). */
  int fill_radius = 3;
  /** Bound on the output and its work space: 4⅛ bytes per voxel at the peak (a 16-bit mean and
   *  weight, FixedPointMean, and a one-bit region mask). */
  double max_bytes = 2048.0 * 1048576.0;
  /** Threads splatting (each a slab of planes); 0: the hardware's. The volume is the same
   *  for any number. */
  int threads = 0;
};

/** What a reconstruction did. Fractions are of the sweep's region (swept_voxels). */
struct ReconstructionReport {
  std::size_t frames_used = 0, frames_skipped = 0;
  std::size_t swept_voxels = 0;     ///< voxels of the sweep's region
  double hole_fraction_before = 0;  ///< of them, reached by no pixel
  double hole_fraction = 0;         ///< of them, still empty after hole filling
};

/** The sweep's volume on a grid aligned with the reference axes (identity direction), its
 *  origin at the lowest corner of the valid frames' bounding box; voxels outside the sweep
 *  are 0. Grey of a voxel: Σ w·g / Σ w over the pixels splatted onto it (rounded), kept as a
 *  running mean in 16-bit fixed point (FixedPointMean.h states its rounding error).
 *  \throws InputError (where: \p source) for a grid over options.max_bytes, before allocating. */
Volume reconstructVolume(const TrackedSequence& sequence, const ReconstructionOptions& options,
                         const std::string& source, ReconstructionReport* report = nullptr);

/** One line for a person: the grid, the frames used and skipped, the hole fractions. */
std::string reconstructionSummary(const VolumeGeometry& geometry, const ReconstructionReport& report);

/** The frames' pixel size [m]: the median over the valid frames of the mean length of the
 *  transform's first two columns (mm per pixel). */
double sequencePixelSize(const TrackedSequence& sequence);

}  // namespace usvs
