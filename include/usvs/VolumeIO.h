#pragma once
/** \file VolumeIO.h
 *  Volumes on disk: the files of ITK, 3D Slicer and PLUS (MetaImage .mhd/.mha, NRRD
 *  .nrrd/.nhdr, NIfTI .nii/.nii.gz, read and written through ITK), and stacks of parallel 2D
 *  B-scans as PNG files (as the paper's simulator used). The files' lengths are in millimetres,
 *  as those tools assume; the world frame is the file's physical frame. */
#include <optional>
#include <string>
#include <vector>

#include "usvs/Volume.h"

namespace usvs {

/** How voxels that are not 8-bit unsigned become the slicer's grey:
 *  g = round(255·(v − min)/(max − min)) clamped to 0..255 (NaN: 0; max = min: 255 from max on,
 *  else 0). An unset bound is the data's finite minimum or maximum. */
struct GreyWindow {
  std::optional<double> min, max;
};

/** Refuses, before allocating, a volume whose voxels need more than max_bytes at
 *  \p bytes_per_voxel each.
 *  \throws InputError naming \p where with the size found. */
void checkVolumeSize(const VolumeGeometry& geometry, double max_bytes, const std::string& where,
                     double bytes_per_voxel = 1.0);

/** Reads a 3D scalar volume file (.mhd/.mha compressed or not, .nrrd/.nhdr, .nii/.nii.gz;
 *  voxels of 8/16/32-bit integers or floats, mapped to grey by \p window) at its physical
 *  place: origin, spacing and direction cosines as the file gives them.
 *  \throws InputError naming the file and what is wrong (unknown extension, 2D or 4D, several
 *  components, unsupported voxel type, truncated data, over \p max_bytes before allocating). */
Volume readVolumeFile(const std::string& path, const GreyWindow& window, double max_bytes);

/** Refuses a path whose extension is not one writeVolumeFile() writes, or whose folder does
 *  not exist.
 *  \throws InputError naming \p option and the path. */
void requireVolumeFileName(const std::string& path, const std::string& option);

/** Writes \p volume with its geometry, in the format of the extension (.mhd + .raw, .mha,
 *  .nrrd, .nhdr + .raw, .nii, .nii.gz), atomically: a reader never sees half a volume. */
void writeVolumeFile(const std::string& path, const Volume& volume);

/** Reads the PNG files of \p folder, sorted by name, as the slices k = 0, 1, ... of a
 *  volume: column → world x, row → world y, slice → world z; colour images are
 *  converted to grey. \p origin_m is the world point of pixel (0, 0) of the first slice.
 *  \throws InputError naming the folder or the file for no PNG, an unreadable file or
 *  slices of different sizes. */
Volume readPngStack(const std::string& folder, const Eigen::Vector2d& pixel_m, double spacing_m,
                    const Eigen::Vector3d& origin_m, double max_bytes);

}  // namespace usvs
