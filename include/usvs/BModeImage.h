#pragma once
/** \file BModeImage.h
 *  One B-mode frame read from a PNG or DICOM file: 8-bit grey pixels, the pixel size and the
 *  part of the image that is scan (../shared/contract.md, "Extensions", "Real images").
 *
 *  Grey levels (every rule gives 0..255):
 *  - MONOCHROME2 samples v of BitsStored b bits: round(v·255 / (2^b − 1)) (the identity for
 *    b = 8); signed samples are first offset by 2^(b−1). MONOCHROME1 is inverted
 *    afterwards (255 − grey).
 *  - RGB (and YBR_RCT / YBR_ICT, which the JPEG 2000 decoder returns as RGB), PALETTE COLOR
 *    (through its palette; entries of more than 8 bits scaled as above with b the entry depth) and
 *    colour PNGs: luma of ITU-R BT.601, grey = 0.299·R + 0.587·G + 0.114·B.
 *  - YBR_FULL and YBR_FULL_422 (as JPEG baseline stores colour): the Y sample, which is that luma.
 *  - PNG: 8-bit grey as it is; 16-bit samples scaled as above (b = 16); alpha ignored.
 *
 *  Pixel size, first found of: the chosen ultrasound region's PhysicalDeltaX/Y (0018,602C/602E),
 *  when both PhysicalUnitsX/YDirection (0018,6024/6026) are 3 (cm); the Pixel Spacing (0028,0030),
 *  unless 0\0 (unknown); the caller's default (the config's image.pixel_mm, always for a PNG). Pixels must be square:
 *  X and Y differing by more than 1 % is refused (no resampling).
 *
 *  The image keeps its full size (pixel coordinates are those of the file); the scan mask
 *  (BScan::scan, see scanMask()) marks the scan inside it. */
#include <string>

#include <opencv2/core.hpp>

#include "usvs/BScan.h"

namespace usvs {

/** Where the pixel size of a BModeImage came from. */
enum class PixelSizeSource {
  dicom_region,   ///< the ultrasound region's PhysicalDeltaX/Y
  pixel_spacing,  ///< the DICOM Pixel Spacing (0028,0030)
  config,         ///< none in the file: the caller's default (image.pixel_mm)
};
/** "dicom_region", "pixel_spacing" or "config" (as features.json spells it). */
const char* toString(PixelSizeSource source);

/** A B-mode frame as read from its file. */
struct BModeImage {
  BScan bscan;                                             ///< grey pixels, geometry (pixel_m [m]), scan mask
  PixelSizeSource pixel_source = PixelSizeSource::config;  ///< where geometry.pixel_m came from
  int frame_count = 1;                                     ///< frames in the file (1 for a PNG)
  cv::Rect region;  ///< bounds [px] of the chosen ultrasound region (the whole image when it has none)
};

/** Reads frame `frame` (0-based) of a PNG or DICOM B-mode file.
 *  The format is told by the content: "DICM" at byte 128 (or the extension .dcm, for a DICOM
 *  file without preamble) is DICOM, the PNG signature PNG. The ultrasound region chosen is the
 *  largest (the first of equal ones) of RegionSpatialFormat 1 (2D) and RegionDataType 1 (tissue);
 *  its bounds RegionLocationMinX0, MinY0, MaxX1, MaxY1 (inclusive, clipped to the image) are the
 *  region scanMask() works in; the other regions' pixels, unless of RegionDataType 1 (tissue) or 2
 *  (colour flow), are not scan (spectral Doppler, traces, grey and colour bars).
 *  \param default_pixel_m pixel size [m] used when the file gives none
 *  \throws InputError naming the file (or --frame) and what was expected: not PNG or DICOM,
 *  unreadable, truncated, no pixel data, an unsupported photometric interpretation, non-square
 *  pixels, frame outside 0..frame_count − 1, an image smaller than 16 × 16 px. */
BModeImage readBModeImage(const std::string& path, int frame, double default_pixel_m);

/** \name Scan mask rule
 *  @{ */
/** Grey level [0..255] at or below which a pixel can belong to the black surroundings of the scan. */
constexpr int kSurroundingsMaxGrey = 2;
/** Side [px] of the square of dark pixels that must fit in the surroundings anywhere (narrower
 *  dark channels, as in dim speckle at a sector's edge, are not surroundings). */
constexpr int kSurroundingsWidth = 7;
/** A colour pixel is an overlay (Doppler colour, coloured markers and text), not echo: its
 *  chroma max(R,G,B) − min(R,G,B) [grey levels] is at least this and at least half of max(R,G,B)
 *  (the tints of a scanner's grey scale stay well below that). */
constexpr int kOverlayMinChroma = 32;

/** The scan mask of a B-mode frame (255 scan, 0 not). Inside `region`, the pixels left once
 *  (a) the overlay pixels (`overlay` != 0) and (b) the black surroundings are taken out; the
 *  surroundings are the wide dark areas (the pixels of grey ≤ kSurroundingsMaxGrey in which a
 *  kSurroundingsWidth square fits: a morphological opening) 4-connected to the region's border:
 *  the black around a sector, beside a linear scan, below its last row. Of what is left the
 *  largest 8-connected part is kept (text, scales and logos standing in the surroundings go),
 *  and the convex hull of its echo (grey > kSurroundingsMaxGrey), less the overlay pixels, is
 *  the scan: linear, sector and
 *  curvilinear scans are convex, and the hull gives back the dark tissue at the scan's edge (a
 *  shadow, dim speckle at a sector's side) that looks like the surroundings. For a curvilinear
 *  probe the black between the face's arc and its chord counts as scan (it lies above the first
 *  echo). Grey overlays inside the scan (white text, calipers) stay: they look like echo.
 *  Returns an empty mask when every pixel of the image is scan (BScan::scan's convention).
 *  \param grey 8-bit grey frame
 *  \param overlay 255 at pixels known not to be echo (colour overlays, the file's regions of
 *  other data), same size as grey, or empty for none
 *  \param region the part of the image [px] that may be scan */
cv::Mat1b scanMask(const cv::Mat1b& grey, const cv::Mat1b& overlay, const cv::Rect& region);
/** @} */

}  // namespace usvs
