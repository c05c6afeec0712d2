#include "usvs/Preprocessing.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "Bilinear.h"

namespace usvs {
namespace {

/** k = ⌊σ/2⌋ for σ ≥ 4 px, else 1. */
int gridStepFor(double sigma_px) { return sigma_px >= 4 ? int(sigma_px / 2) : 1; }

/** σ_k = √(σ² − k²/12)/k [nodes]: the Gaussian on the nodes that, after the k × k block
 *  means, keeps the blur's variance σ² [px²]. */
double nodeSigma(double sigma_px, int k) {
  return k == 1 ? sigma_px : std::sqrt(sigma_px * sigma_px - k * k / 12.0) / k;
}

/** \p m reallocated to \p size and zeroed when it has another size (its values kept otherwise). */
void ensureSize(cv::Mat1f& m, cv::Size size) {
  if (m.size() != size) m = cv::Mat1f::zeros(size);
}

/** \p r grown by \p by on every side, clipped to \p bounds. */
cv::Rect grown(const cv::Rect& r, int by, const cv::Rect& bounds) {
  return cv::Rect(r.x - by, r.y - by, r.width + 2 * by, r.height + 2 * by) & bounds;
}

/** \p means[i] = \p scale × the sum of \p sums[k i .. k i + k − 1], for i < \p n. */
void blockSums(const float* sums, int n, int k, float scale, float* means) {
  for (int i = 0; i < n; ++i) {
    float s = 0;
    for (int x = i * k; x < (i + 1) * k; ++x) s += sums[x];
    means[i] = s * scale;
  }
}

}  // namespace

double SmoothedMap::at(double u, double v) const {
  if (step == 1) return sampleBilinear(pixels, u, v);
  const double o = 0.5 * (step - 1);
  return sampleBilinear(pixels, (u - o) / step, (v - o) / step);
}

Preprocessor::Preprocessor(const ContourParameters& config)
    : lut_(1, 256),
      grey_levels_(config.intensity == IntensityKind::log),
      step_(gridStepFor(config.smoothing_px)),
      sigma_k_(nodeSigma(config.smoothing_px, step_)),
      taps_(config.smoothing_px > 0 ? (cvRound(8 * sigma_k_ + 1) | 1) : 1) {
  const double decibels_per_decade = config.intensity == IntensityKind::power ? 10.0 : 20.0;
  for (int g = 0; g < 256; ++g)
    lut_(0, g) = config.intensity == IntensityKind::log
                     ? float(g)
                     : float(std::pow(10.0, config.dynamic_range_db * (g / 255.0 - 1.0) / decibels_per_decade));
}

const IntensityMaps& Preprocessor::intensity(const BScan& image, const cv::Rect& roi) {
  const int k = step_;
  const cv::Size size = image.pixels.size(), grid(size.width / k, size.height / k);
  const cv::Rect frame(cv::Point(), size), grid_frame(cv::Point(), grid);
  const cv::Rect region = roi.empty() ? frame : roi & frame;
  ensureSize(maps_.linear.pixels, size);
  ensureSize(maps_.smoothed.pixels, grid);
  maps_.linear.geometry = maps_.smoothed.geometry = image.geometry;
  maps_.smoothed.step = k;
  maps_.grey = image.pixels;
  maps_.scan = image.scan;
  maps_.region = region == frame ? cv::Rect() : region;

  // The nodes J is read from on the region (bilinear: those on either side of each pixel),
  // the nodes the smoothing reads for them, and the pixels P is needed on: the region (the
  // edge fit) and the blocks of those nodes.
  cv::Rect nodes = region;
  if (k > 1) {
    const double o = 0.5 * (k - 1);
    const int x0 = int(std::floor((region.x - o) / k)), y0 = int(std::floor((region.y - o) / k));
    const int x1 = int(std::floor((region.br().x - 1 - o) / k)) + 2,
              y1 = int(std::floor((region.br().y - 1 - o) / k)) + 2;
    nodes = cv::Rect(x0, y0, x1 - x0, y1 - y0) & grid_frame;
  }
  const cv::Rect padded = grown(nodes, taps_ / 2, grid_frame);
  const cv::Rect blocks(padded.x * k, padded.y * k, padded.width * k, padded.height * k);
  if (k == 1) {
    mapLinear(image, blocks);
  } else {
    blockMeans(image, padded);
    // The region's pixels right of and below the last whole block (a frame whose size is not
    // a multiple of k).
    const cv::Rect right(blocks.br().x, region.y, region.br().x - blocks.br().x, region.height);
    const cv::Rect below(region.x, blocks.br().y, region.width, region.br().y - blocks.br().y);
    for (const cv::Rect& rest : {right, below})
      if (rest.width > 0 && rest.height > 0) mapLinear(image, rest);
  }
  smooth(image, nodes, padded);
  return maps_;
}

void Preprocessor::blockMeans(const BScan& image, const cv::Rect& nodes) {
  const int k = step_, width = nodes.width * k;
  std::array<float, 256> lut;  // a copy on the stack, which no store to P can alias (no reloads)
  std::copy_n(lut_.ptr<float>(0), 256, lut.begin());
  const bool masked = !image.scan.empty();
  ensureSize(blocks_, maps_.smoothed.pixels.size());
  if (masked) ensureSize(mask_blocks_, maps_.smoothed.pixels.size());
  sums_.resize(2 * std::size_t(width));
  float* const column_P = sums_.data();
  float* const column_M = column_P + width;
  // P = LUT(g)·M on a row of the blocks (M: 1 in the scan, 0 outside), added to the sums of
  // P and M down each column of the blocks.
  auto mapRow = [&](int row) {
    const uchar* g = image.pixels.ptr(row) + nodes.x * k;
    float* P = maps_.linear.pixels.ptr<float>(row) + nodes.x * k;
    if (!masked) {
      for (int x = 0; x < width; ++x) column_P[x] += P[x] = lut[g[x]];
      return;
    }
    const uchar* scan = image.scan.ptr(row) + nodes.x * k;
    for (int x = 0; x < width; ++x) {
      const float in_scan = scan[x] != 0 ? 1.f : 0.f;
      column_P[x] += P[x] = in_scan * lut[g[x]];
      column_M[x] += in_scan;
    }
  };
  const float area = 1.0f / float(k * k);
  for (int j = nodes.y; j < nodes.br().y; ++j) {
    std::fill(sums_.begin(), sums_.end(), 0.f);
    for (int row = j * k; row < (j + 1) * k; ++row) mapRow(row);
    blockSums(column_P, nodes.width, k, area, blocks_.ptr<float>(j) + nodes.x);
    if (masked) blockSums(column_M, nodes.width, k, area, mask_blocks_.ptr<float>(j) + nodes.x);
  }
}

void Preprocessor::mapLinear(const BScan& image, const cv::Rect& r) {
  cv::Mat1f P = maps_.linear.pixels(r);
  if (grey_levels_)
    image.pixels(r).convertTo(P, CV_32F);  // the table is P = g: a conversion, several times faster
  else
    cv::LUT(image.pixels(r), lut_, P);
  if (!image.scan.empty()) P.setTo(0, image.scan(r) == 0);
}

void Preprocessor::smooth(const BScan& image, const cv::Rect& nodes, const cv::Rect& padded) {
  const int k = step_;
  const cv::Rect blocks(padded.x * k, padded.y * k, padded.width * k, padded.height * k);
  cv::Mat1f J = maps_.smoothed.pixels(nodes);
  if (taps_ == 1 && k == 1) {
    maps_.linear.pixels(nodes).copyTo(J);
    return;
  }
  // Sub-matrices of the whole grid: the filter reads the nodes around `nodes` (padded) and
  // extrapolates only at the grid's own border, so J on `nodes` is that of the whole frame.
  const cv::Mat1f& source = k > 1 ? blocks_ : maps_.linear.pixels;
  const cv::Size kernel(taps_, taps_);
  cv::GaussianBlur(source(nodes), J, kernel, sigma_k_, sigma_k_, cv::BORDER_REPLICATE);
  if (image.scan.empty()) return;
  ensureSize(mask_smoothed_, maps_.smoothed.pixels.size());
  if (k == 1) {
    ensureSize(mask_, image.pixels.size());
    cv::Mat1f mask_pixels = mask_(blocks);
    image.scan(blocks).convertTo(mask_pixels, CV_32F, 1.0 / 255);
  }
  const cv::Mat1f& mask_source = k > 1 ? mask_blocks_ : mask_;
  cv::Mat1f M = mask_smoothed_(nodes);
  cv::GaussianBlur(mask_source(nodes), M, kernel, sigma_k_, sigma_k_, cv::BORDER_REPLICATE);
  for (int j = 0; j < nodes.height; ++j) {
    const float* in_scan = mask_source.ptr<float>(nodes.y + j) + nodes.x;
    const float* m = M.ptr<float>(j);
    float* out = J.ptr<float>(j);
    for (int i = 0; i < nodes.width; ++i) out[i] = in_scan[i] > 0 ? out[i] / std::max(m[i], 1e-6f) : 0.f;
  }
}

double contrastDb(const ContourParameters& config, double a, double b) {
  if (config.intensity == IntensityKind::log) return (a - b) * config.dynamic_range_db / 255.0;
  if (a <= 0 || b <= 0) return a > b ? HUGE_VAL : -HUGE_VAL;
  return (config.intensity == IntensityKind::power ? 10.0 : 20.0) * std::log10(a / b);
}

}  // namespace usvs
