#pragma once
/** \file ImageFile.h
 *  3D image files through ITK's image IO (MetaImage, NRRD, NIfTI), private to src/: the
 *  volume reader and writer (VolumeIO.cpp) and the tracked sequences (TrackedSequence.cpp).
 *  ITK stays out of the public headers, and this header stays free of Eigen: ITK 5.2 brings
 *  its own copy of Eigen, which must never meet the project's in one translation unit. */
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace usvs {

/** The grid of an image file, in the file's units (mm). Voxel (i, j, k) lies at
 *  origin + D·(i·s0, j·s1, k·s2) with D's column a = direction[3a .. 3a + 2]. */
struct ImageGrid {
  std::array<int, 3> size{};
  std::array<double, 3> spacing_mm{};
  std::array<double, 3> origin_mm{};
  std::array<double, 9> direction{};  ///< column-major: the world directions of the axes i, j, k
};

/** An image file opened through ITK: the header is read at construction, the voxels by
 *  readGrey(), so that a caller can refuse the grid (its size against a memory bound, its
 *  direction) before anything is allocated. */
class ImageFileReader {
 public:
  /** Reads the header of \p path, which should hold \p what ("a 3D volume").
   *  \throws InputError naming the file: no such file, an extension no IO reads, an unreadable
   *  header, not 3D, several components per voxel, an unsupported voxel type. */
  ImageFileReader(const std::string& path, const std::string& what);
  ~ImageFileReader();
  ImageFileReader(const ImageFileReader&) = delete;
  ImageFileReader& operator=(const ImageFileReader&) = delete;

  const ImageGrid& grid() const { return grid_; }
  /** Whether the voxels are 8-bit unsigned (read as they are; else mapped by the window). */
  bool isGrey8() const;
  /** The bytes of one voxel as stored (1 for 8-bit grey). */
  int voxelBytes() const;
  /** The voxel type, as a person says it ("16-bit signed"). */
  std::string voxelType() const;
  /** The header's fields that ITK does not interpret itself (a MetaImage's extra keys). */
  std::map<std::string, std::string> fields() const;
  /** The voxels, i fastest, as grey: 8-bit unsigned as they are, other types by
   *  g = round(255·(v − lo)/(hi − lo)) clamped to 0..255 (NaN: 0; hi = lo: 255 from hi on,
   *  else 0), unset lo, hi being the data's finite minimum, maximum.
   *  \throws InputError naming the file for data that are truncated or unreadable. */
  std::vector<std::uint8_t> readGrey(std::optional<double> lo, std::optional<double> hi);

 private:
  struct Io;
  std::unique_ptr<Io> io_;
  std::string path_, what_;
  ImageGrid grid_;
};

/** Whether writeGreyImage() writes a file of this name (.mhd, .mha, .nrrd, .nhdr, .nii, .nii.gz). */
bool canWriteImageFile(const std::string& path);

/** Writes an 8-bit 3D image with its grid; the format follows the extension (.mhd + .raw,
 *  .mha, .nrrd, .nhdr + .raw, .nii, .nii.gz). The files appear whole or not at all: they are
 *  written in a temporary folder beside \p path and renamed into place, data file first. */
void writeGreyImage(const std::string& path, const ImageGrid& grid, const std::uint8_t* voxels);

}  // namespace usvs
