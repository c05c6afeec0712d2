#pragma once
/** \file Preprocessing.h
 *  The intensity map J that the region force of the polar contour acts on: the B-scan's
 *  grey levels with the log compression undone (power or envelope) and Gaussian-smoothed.
 *  Smoothing the power rather than its log removes the edge bias of log-compressed
 *  speckle (../shared/method.md, "Pitfalls"): the mean power is the echogenicity map
 *  convolved with |PSF|², so its half-way level sits on the true boundary. */
#include "usvs/BScan.h"
#include "usvs/Config.h"

namespace usvs {

/** Turns B-scans into intensity maps J, reusing its buffers (no allocation per frame of
 *  equal size). Grey level g ∈ 0..255 maps to
 *    power:    J = 10^(D·(g/255 − 1)/10)  (D = dynamic_range_db; J = 1 at white)
 *    envelope: J = 10^(D·(g/255 − 1)/20)
 *    log:      J = g
 *  then J is smoothed by a Gaussian of σ = smoothing_px. */
class Preprocessor {
 public:
  explicit Preprocessor(const ContourConfig& config);

  /** The smoothed intensity map of \p image (a reference to the internal buffer, valid
   *  until the next call). */
  const FloatImage& intensity(const BScan& image);

 private:
  cv::Mat1f lut_;       ///< 1 × 256: grey level → linear intensity
  cv::Mat1f linear_;
  FloatImage smoothed_;
  double sigma_px_;
};

/** Contrast [dB] between two mean intensities \p a, \p b of a map made by a Preprocessor
 *  of \p config (> 0 when a > b): 10 log10(a/b) for power, 20 log10(a/b) for envelope,
 *  (a − b)·D/255 for grey levels. */
double contrastDb(const ContourConfig& config, double a, double b);

}  // namespace usvs
