#pragma once
/** \file PngFile.h
 *  PNG files, through libspng: the B-scans, masks and figures usvs writes, and the B-mode
 *  images, desired B-scans and slice stacks it reads. Images come back in OpenCV's channel
 *  order (BGR, BGRA), as cv::imread gives them, so that colour conversions read as elsewhere.
 *  Not OpenCV's imgcodecs: with its GDAL, OpenEXR and TIFF it loads 139 shared libraries into
 *  every process (docs/development.md). */
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace usvs {

/** The bytes of the PNG file \p path, once its structure is checked (signature, then chunks
 *  with their CRC-32, ending with IEND), so that a damaged file is refused with one message
 *  naming it. The file is read once.
 *  \throws InputError naming the file and what is wrong. */
std::vector<unsigned char> readPngFile(const std::string& path);

/** The image of the PNG bytes \p bytes (of the file \p path, for messages), its samples as
 *  stored: CV_8U or CV_16U; 1 channel for grey (an alpha channel dropped), 3 for colour (BGR),
 *  4 with alpha (BGRA); palettes and grey levels under 8 bits expanded to 8 bits.
 *  \throws InputError naming \p path when libspng cannot decode them. */
cv::Mat decodePng(const std::vector<unsigned char>& bytes, const std::string& path);

/** decodePng(readPngFile(path), path). */
cv::Mat readPngImage(const std::string& path);

/** The 8-bit grey levels of the PNG file \p path: grey as stored, colour (with or without alpha)
 *  as its luma (cv::COLOR_BGR2GRAY).
 *  \throws InputError naming \p path when it cannot be read or is not 8-bit. */
cv::Mat1b readGreyPng(const std::string& path);

/** Writes \p image (CV_8UC1 or CV_16UC1 grey, CV_8UC3 BGR) to \p path as a PNG; false when it
 *  cannot be encoded or written (the caller names the option). */
bool writePngImage(const std::string& path, const cv::Mat& image);

}  // namespace usvs
