#pragma once
/** \file MjpegAvi.h
 *  Motion-JPEG in an AVI 1.0 file (RIFF 'AVI ': the hdrl list with one video stream, the movi
 *  list of '00dc' frames, the idx1 index), each frame a baseline JPEG from libjpeg-turbo.
 *  Not OpenCV's videoio: it loads 243 shared libraries (GStreamer, FFmpeg) into every process
 *  (docs/development.md). The sizes of RIFF are 32-bit: a file stops taking frames at 2 GiB
 *  (no OpenDML extension), and close() reports the frames it lost. */
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace usvs {

class MjpegAviWriter {
 public:
  /** Opens \p path for \p size frames shown at \p rate_hz [1/s].
   *  \throws InputError naming \p path when it cannot be opened for writing */
  MjpegAviWriter(const std::string& path, double rate_hz, cv::Size size, int quality = 90);
  MjpegAviWriter(const MjpegAviWriter&) = delete;
  MjpegAviWriter& operator=(const MjpegAviWriter&) = delete;
  /** Finishes the file as close() does, quietly. */
  ~MjpegAviWriter();

  /** Appends the CV_8UC3 BGR frame \p bgr of the writer's size. After a failure (encoding,
   *  writing, the 2 GiB limit) the frames that follow are dropped and close() reports it. */
  void write(const cv::Mat3b& bgr);
  /** The frame count, the stream length and the chunk sizes written into the headers, and
   *  the index appended: the file is complete.
   *  \throws InputError naming the file when a frame could not be written */
  void close();
  int frames() const { return int(index_.size()); }

 private:
  struct IndexEntry {
    std::uint32_t offset, size;  ///< from the 'movi' fourcc, of the frame's data
  };
  bool finish();

  std::string path_;
  std::ofstream out_;
  void* compressor_;  ///< libjpeg-turbo's tjhandle
  cv::Size size_;
  int quality_;
  std::vector<IndexEntry> index_;
  std::string failure_;
  bool closed_ = false;
};

}  // namespace usvs
