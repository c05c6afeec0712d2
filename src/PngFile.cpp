#include "usvs/PngFile.h"

#include <spng.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include <opencv2/imgproc.hpp>

#include "usvs/Error.h"

namespace usvs {
namespace {

std::uint32_t bigEndian32(const unsigned char* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}

/** zlib's fastest level and one row filter: a B-scan's speckle compresses little whatever the
 *  effort, and libspng's default (level 6, the best of five filters per row) spent half of a
 *  `usvs segment --write-image` of a 1152 × 864 frame in encoding. */
constexpr int kCompressionLevel = 1;
constexpr int kFilters = SPNG_FILTER_CHOICE_UP;

/** The largest image decoded [bytes]: a header may announce any size up to 2^31 − 1 pixels a side. */
constexpr std::size_t kMaxDecodedBytes = std::size_t(1) << 30;

using Context = std::unique_ptr<spng_ctx, decltype(&spng_ctx_free)>;

/** libspng's output format for a PNG of header \p h (colour type, bit depth), and the OpenCV
 *  type it decodes to. */
struct Layout {
  int format;
  int type;
};

Layout layoutOf(const spng_ihdr& h) {
  const bool wide = h.bit_depth == 16;
  switch (h.color_type) {
    case SPNG_COLOR_TYPE_GRAYSCALE: return wide ? Layout{SPNG_FMT_PNG, CV_16UC1} : Layout{SPNG_FMT_G8, CV_8UC1};
    case SPNG_COLOR_TYPE_GRAYSCALE_ALPHA: return {SPNG_FMT_PNG, wide ? CV_16UC2 : CV_8UC2};
    case SPNG_COLOR_TYPE_TRUECOLOR: return wide ? Layout{SPNG_FMT_PNG, CV_16UC3} : Layout{SPNG_FMT_RGB8, CV_8UC3};
    case SPNG_COLOR_TYPE_TRUECOLOR_ALPHA:
      return wide ? Layout{SPNG_FMT_RGBA16, CV_16UC4} : Layout{SPNG_FMT_RGBA8, CV_8UC4};
    default:  // indexed
      return {SPNG_FMT_RGB8, CV_8UC3};
  }
}

/** The decoded samples in OpenCV's order: grey without its alpha, RGB(A) as BGR(A). */
cv::Mat toOpenCvOrder(const cv::Mat& decoded) {
  cv::Mat out;
  switch (decoded.channels()) {
    case 2: cv::extractChannel(decoded, out, 0); break;
    case 3: cv::cvtColor(decoded, out, cv::COLOR_RGB2BGR); break;
    case 4: cv::cvtColor(decoded, out, cv::COLOR_RGBA2BGRA); break;
    default: out = decoded;
  }
  return out;
}

}  // namespace

std::vector<unsigned char> readPngFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "a readable PNG image", "cannot open it");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  auto corrupt = [&](const std::string& what) { throw InputError(path, "a readable PNG image", what); };
  if (bytes.size() < 8 || !std::equal(signature, signature + 8, bytes.begin())) corrupt("no PNG signature");
  for (std::size_t at = 8;;) {
    if (bytes.size() - at < 12) corrupt("truncated: the file ends inside a chunk, before IEND");
    const std::uint32_t length = bigEndian32(&bytes[at]);
    if (length > bytes.size() - at - 12) corrupt("truncated: a chunk is longer than the rest of the file");
    const unsigned char* type = &bytes[at + 4];
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), type, uInt(length + 4));
    if (crc != bigEndian32(type + 4 + length))
      corrupt("chunk " + std::string(type, type + 4) + " has a wrong CRC (the file is damaged)");
    if (std::equal(type, type + 4, "IEND")) return bytes;
    at += 12 + std::size_t(length);
  }
}

cv::Mat decodePng(const std::vector<unsigned char>& bytes, const std::string& path) {
  Context ctx(spng_ctx_new(0), spng_ctx_free);
  auto fail = [&](int error) { throw InputError(path, "a readable PNG image", spng_strerror(error)); };
  if (!ctx) fail(SPNG_EMEM);
  spng_ihdr ihdr{};
  if (int e = spng_set_png_buffer(ctx.get(), bytes.data(), bytes.size())) fail(e);
  if (int e = spng_get_ihdr(ctx.get(), &ihdr)) fail(e);
  const Layout layout = layoutOf(ihdr);
  std::size_t size = 0;
  if (int e = spng_decoded_image_size(ctx.get(), layout.format, &size)) fail(e);
  if (size > kMaxDecodedBytes)
    throw InputError(path, "a PNG image of at most 1 GiB decoded",
                     std::to_string(ihdr.width) + "×" + std::to_string(ihdr.height) + " pixels");
  cv::Mat decoded(int(ihdr.height), int(ihdr.width), layout.type);
  if (decoded.total() * decoded.elemSize() != size) fail(SPNG_EINTERNAL);
  if (int e = spng_decode_image(ctx.get(), decoded.data, size, layout.format, 0)) fail(e);
  return toOpenCvOrder(decoded);
}

cv::Mat readPngImage(const std::string& path) { return decodePng(readPngFile(path), path); }

cv::Mat1b readGreyPng(const std::string& path) {
  const cv::Mat image = readPngImage(path);
  if (image.depth() != CV_8U) throw InputError(path, "an 8-bit PNG", "another bit depth");
  if (image.channels() == 1) return image;
  cv::Mat1b grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

bool writePngImage(const std::string& path, const cv::Mat& image) {
  const int type = image.type();
  if (image.empty() || (type != CV_8UC1 && type != CV_16UC1 && type != CV_8UC3)) return false;
  cv::Mat samples;
  if (type == CV_8UC3)
    cv::cvtColor(image, samples, cv::COLOR_BGR2RGB);
  else
    samples = image.isContinuous() ? image : image.clone();
  Context ctx(spng_ctx_new(SPNG_CTX_ENCODER), spng_ctx_free);
  if (!ctx) return false;
  spng_ihdr ihdr{};
  ihdr.width = std::uint32_t(image.cols);
  ihdr.height = std::uint32_t(image.rows);
  ihdr.bit_depth = type == CV_16UC1 ? 16 : 8;
  ihdr.color_type = type == CV_8UC3 ? SPNG_COLOR_TYPE_TRUECOLOR : SPNG_COLOR_TYPE_GRAYSCALE;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return false;
  const std::size_t size = samples.total() * samples.elemSize();
  const bool encoded = spng_set_png_file(ctx.get(), file) == 0 && spng_set_ihdr(ctx.get(), &ihdr) == 0 &&
                       spng_set_option(ctx.get(), SPNG_IMG_COMPRESSION_LEVEL, kCompressionLevel) == 0 &&
                       spng_set_option(ctx.get(), SPNG_FILTER_CHOICE, kFilters) == 0 &&
                       spng_encode_image(ctx.get(), samples.data, size, SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE) == 0;
  ctx.reset();  // flushes before the file is closed
  return std::fclose(file) == 0 && encoded;
}

}  // namespace usvs
