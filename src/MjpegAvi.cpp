#include "usvs/MjpegAvi.h"

#include <turbojpeg.h>

#include <algorithm>
#include <cmath>

#include "usvs/Error.h"

namespace usvs {
namespace {

/** The largest file [bytes]: RIFF's sizes are 32-bit, and readers that take them signed stop at
 *  2^31 − 1. */
constexpr std::uint64_t kMaxFileBytes = (std::uint64_t(1) << 31) - 1;
/** Offsets in the file of the fields close() fills in (the layout of MjpegAviWriter's header). */
constexpr std::streamoff kRiffSize = 4, kTotalFrames = 48, kAvihBuffer = 60, kStreamLength = 140, kStrhBuffer = 144,
                         kMoviSize = 216, kMoviFourcc = 220;
constexpr std::uint32_t kHasIndex = 0x10, kKeyFrame = 0x10;

void put32(std::string& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(char((v >> (8 * i)) & 0xFF));
}
void put16(std::string& b, std::uint16_t v) {
  b.push_back(char(v & 0xFF));
  b.push_back(char(v >> 8));
}
void fourcc(std::string& b, const char* c) { b.append(c, 4); }

/** RIFF 'AVI ', hdrl (avih, strl: strh, strf) and the movi list's head, sizes and counts
 *  left at 0 for close(). */
std::string header(double rate_hz, cv::Size size) {
  const std::uint32_t w = std::uint32_t(size.width), h = std::uint32_t(size.height);
  const std::uint32_t scale = 1000, rate = std::uint32_t(std::lround(rate_hz * scale));
  std::string b;
  fourcc(b, "RIFF");
  put32(b, 0);
  fourcc(b, "AVI ");
  fourcc(b, "LIST");
  put32(b, 192);
  fourcc(b, "hdrl");
  fourcc(b, "avih");
  put32(b, 56);
  put32(b, std::uint32_t(std::lround(1e6 / rate_hz)));  // dwMicroSecPerFrame
  for (std::uint32_t v : {0u, 0u, kHasIndex, 0u, 0u, 1u, 0u, w, h, 0u, 0u, 0u, 0u}) put32(b, v);
  fourcc(b, "LIST");
  put32(b, 116);
  fourcc(b, "strl");
  fourcc(b, "strh");
  put32(b, 56);
  fourcc(b, "vids");
  fourcc(b, "MJPG");
  for (std::uint32_t v : {0u, 0u, 0u, scale, rate, 0u, 0u, 0u, 0xFFFFFFFFu, 0u}) put32(b, v);
  for (std::uint16_t v : {std::uint16_t(0), std::uint16_t(0), std::uint16_t(w), std::uint16_t(h)}) put16(b, v);
  fourcc(b, "strf");
  put32(b, 40);
  for (std::uint32_t v : {40u, w, h}) put32(b, v);
  put16(b, 1);   // biPlanes
  put16(b, 24);  // biBitCount
  fourcc(b, "MJPG");
  for (std::uint32_t v : {w * h * 3, 0u, 0u, 0u, 0u}) put32(b, v);
  fourcc(b, "LIST");
  put32(b, 0);
  fourcc(b, "movi");
  return b;
}

}  // namespace

MjpegAviWriter::MjpegAviWriter(const std::string& path, double rate_hz, cv::Size size, int quality)
    : path_(path),
      out_(path, std::ios::binary | std::ios::trunc),
      compressor_(tjInitCompress()),
      size_(size),
      quality_(quality) {
  const std::string head = header(rate_hz, size);
  out_.write(head.data(), std::streamsize(head.size()));
  if (!out_ || !compressor_) {
    if (compressor_) tjDestroy(compressor_);
    throw InputError("--video " + path, "a writable .avi path");
  }
}

MjpegAviWriter::~MjpegAviWriter() {
  if (!closed_) finish();
  tjDestroy(compressor_);
}

void MjpegAviWriter::write(const cv::Mat3b& bgr) {
  if (!failure_.empty() || closed_) return;
  if (bgr.size() != size_) {
    failure_ = "a frame of another size";
    return;
  }
  unsigned char* jpeg = nullptr;
  unsigned long bytes = 0;
  if (tjCompress2(compressor_, bgr.data, bgr.cols, int(bgr.step), bgr.rows, TJPF_BGR, &jpeg, &bytes, TJSAMP_420,
                  quality_, 0) != 0) {
    failure_ = std::string("JPEG encoding failed: ") + tjGetErrorStr2(compressor_);
    tjFree(jpeg);
    return;
  }
  const std::uint64_t at = std::uint64_t(out_.tellp());
  const std::uint32_t padded = std::uint32_t(bytes + (bytes & 1));
  if (at + 8 + padded + 16 * (index_.size() + 1) + 8 > kMaxFileBytes) {
    failure_ = "the AVI limit of 2 GiB reached";
    tjFree(jpeg);
    return;
  }
  std::string chunk;
  fourcc(chunk, "00dc");
  put32(chunk, std::uint32_t(bytes));
  chunk.append(reinterpret_cast<const char*>(jpeg), bytes);
  if (bytes & 1) chunk.push_back('\0');
  tjFree(jpeg);
  out_.write(chunk.data(), std::streamsize(chunk.size()));
  if (!out_) {
    failure_ = "writing failed";
    return;
  }
  index_.push_back({std::uint32_t(at - kMoviFourcc), std::uint32_t(bytes)});
}

bool MjpegAviWriter::finish() {
  closed_ = true;
  const std::uint32_t end_of_movi = std::uint32_t(out_.tellp());
  std::uint32_t largest = 0;
  std::string idx1;
  fourcc(idx1, "idx1");
  put32(idx1, std::uint32_t(16 * index_.size()));
  for (const IndexEntry& e : index_) {
    fourcc(idx1, "00dc");
    put32(idx1, kKeyFrame);
    put32(idx1, e.offset);
    put32(idx1, e.size);
    largest = std::max(largest, e.size);
  }
  out_.write(idx1.data(), std::streamsize(idx1.size()));
  const std::uint32_t file_size = std::uint32_t(out_.tellp());
  auto patch = [&](std::streamoff at, std::uint32_t v) {
    std::string b;
    put32(b, v);
    out_.seekp(at);
    out_.write(b.data(), 4);
  };
  patch(kRiffSize, file_size - 8);
  patch(kTotalFrames, std::uint32_t(index_.size()));
  patch(kAvihBuffer, largest);
  patch(kStreamLength, std::uint32_t(index_.size()));
  patch(kStrhBuffer, largest);
  patch(kMoviSize, end_of_movi - std::uint32_t(kMoviFourcc));
  out_.close();
  return !out_.fail();
}

void MjpegAviWriter::close() {
  if (closed_) return;
  const bool written = finish();
  if (!failure_.empty() || !written)
    throw InputError("--video " + path_, "a writable .avi path",
                     "frames written: " + std::to_string(index_.size()) + ", then " +
                         (failure_.empty() ? "writing failed" : failure_));
}

}  // namespace usvs
