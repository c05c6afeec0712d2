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

/** The intensity maps of one B-scan: what the contour reads. */
struct IntensityMaps {
  FloatImage linear;    ///< P: the grey levels mapped to intensity, unsmoothed (the edge fit's data)
  FloatImage smoothed;  ///< J: P smoothed by a Gaussian of σ = smoothing_px (the region force's)
  cv::Mat1b scan;       ///< the B-scan's scan region (BScan::scan; empty: every pixel): nothing outside acts
};

/** Turns B-scans into intensity maps, reusing its buffers (no allocation per frame of
 *  equal size). Grey level g ∈ 0..255 maps to
 *    power:    P = 10^(D·(g/255 − 1)/10)  (D = dynamic_range_db; P = 1 at white)
 *    envelope: P = 10^(D·(g/255 − 1)/20)
 *    log:      P = g
 *  then J is P smoothed by a Gaussian of σ = smoothing_px. With a scan region M, the
 *  smoothing is normalised to it, J = G∗(M·P) / G∗M on M, so that no pixel outside the scan
 *  reaches J; J = 0 outside. */
class Preprocessor {
 public:
  explicit Preprocessor(const ContourParameters& config);

  /** The intensity maps of \p image (a reference to the internal buffers, valid until the
   *  next call). */
  const IntensityMaps& intensity(const BScan& image);

  /** Taps of each of the two 1-D passes of the smoothing: round(8σ + 1), made odd (the
   *  Gaussian cut at ±4σ); 1 without smoothing. */
  int kernelTaps() const { return taps_; }

 private:
  cv::Mat1f lut_;  ///< 1 × 256: grey level → linear intensity
  IntensityMaps maps_;
  double sigma_px_;
  int taps_;
  cv::Mat1f mask_, mask_smoothed_;  ///< M and G∗M, with a scan region only
};

/** Contrast [dB] between two mean intensities \p a, \p b of a map made by a Preprocessor
 *  of \p config (> 0 when a > b): 10 log10(a/b) for power, 20 log10(a/b) for envelope,
 *  (a − b)·D/255 for grey levels. */
double contrastDb(const ContourParameters& config, double a, double b);

}  // namespace usvs
