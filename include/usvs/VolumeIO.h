#pragma once
/** \file VolumeIO.h
 *  Volumes on disk: MetaImage .mhd/.raw (the format of UsTK, PLUS, ITK and 3D Slicer)
 *  and stacks of parallel 2D B-scans as PNG files (as the paper's simulator used).
 *  MetaImage spacing and offset are in millimetres, as those tools assume. */
#include <string>
#include <vector>

#include "usvs/Volume.h"

namespace usvs {

/** Refuses, before allocating, a volume larger than max_bytes.
 *  \throws InputError naming \p where with the size found. */
void checkVolumeSize(const VolumeGeometry& geometry, double max_bytes, const std::string& where);

/** Reads an uncompressed 3D MET_UCHAR MetaImage with an identity TransformMatrix.
 *  \throws InputError naming the file and the key for a missing, malformed or
 *  unsupported header, or a data file of the wrong size. */
Volume readMetaImage(const std::string& mhd_path, double max_bytes);

/** Writes \p volume as mhd_path and its .raw beside it (atomically: through a temporary
 *  file renamed at the end, so a reader never sees half a volume). */
void writeMetaImage(const std::string& mhd_path, const Volume& volume);

/** The bytes of the PNG file \p path, for cv::imdecode, once its structure is checked
 *  (signature, then chunks with their CRC-32, ending with IEND), so that a damaged file is
 *  refused with one message naming it before a decoder (libpng, which prints its own
 *  complaints on stderr) sees it. The file is read once.
 *  \throws InputError naming the file and what is wrong. */
std::vector<unsigned char> readPngFile(const std::string& path);

/** Reads the PNG files of \p folder, sorted by name, as the slices k = 0, 1, ... of a
 *  volume: column → world x, row → world y, slice → world z; colour images are
 *  converted to grey. \p origin_m is the world point of pixel (0, 0) of the first slice.
 *  \throws InputError naming the folder or the file for no PNG, an unreadable file or
 *  slices of different sizes. */
Volume readPngStack(const std::string& folder, const Eigen::Vector2d& pixel_m, double spacing_m,
                    const Eigen::Vector3d& origin_m, double max_bytes);

}  // namespace usvs
