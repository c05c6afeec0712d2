#include "usvs/Preprocessing.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace usvs {

Preprocessor::Preprocessor(const ContourParameters& config)
    : lut_(1, 256),
      sigma_px_(config.smoothing_px),
      taps_(config.smoothing_px > 0 ? (cvRound(8 * config.smoothing_px + 1) | 1) : 1) {
  const double decibels_per_decade = config.intensity == IntensityKind::power ? 10.0 : 20.0;
  for (int g = 0; g < 256; ++g)
    lut_(0, g) = config.intensity == IntensityKind::log
                     ? float(g)
                     : float(std::pow(10.0, config.dynamic_range_db * (g / 255.0 - 1.0) / decibels_per_decade));
}

const IntensityMaps& Preprocessor::intensity(const BScan& image) {
  cv::LUT(image.pixels, lut_, maps_.linear.pixels);
  maps_.linear.geometry = maps_.smoothed.geometry = image.geometry;
  maps_.scan = image.scan;
  if (!image.scan.empty()) maps_.linear.pixels.setTo(0, image.scan == 0);
  if (sigma_px_ > 0)
    cv::GaussianBlur(maps_.linear.pixels, maps_.smoothed.pixels, cv::Size(taps_, taps_), sigma_px_, sigma_px_,
                     cv::BORDER_REPLICATE);
  else
    maps_.linear.pixels.copyTo(maps_.smoothed.pixels);
  if (!image.scan.empty() && sigma_px_ > 0) {
    image.scan.convertTo(mask_, CV_32F, 1.0 / 255);
    cv::GaussianBlur(mask_, mask_smoothed_, cv::Size(taps_, taps_), sigma_px_, sigma_px_, cv::BORDER_REPLICATE);
    cv::divide(maps_.smoothed.pixels, cv::max(mask_smoothed_, 1e-6f), maps_.smoothed.pixels);
    maps_.smoothed.pixels.setTo(0, image.scan == 0);
  }
  return maps_;
}

double contrastDb(const ContourParameters& config, double a, double b) {
  if (config.intensity == IntensityKind::log) return (a - b) * config.dynamic_range_db / 255.0;
  if (a <= 0 || b <= 0) return a > b ? HUGE_VAL : -HUGE_VAL;
  return (config.intensity == IntensityKind::power ? 10.0 : 20.0) * std::log10(a / b);
}

}  // namespace usvs
