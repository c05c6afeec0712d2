#pragma once
/** \file Preprocessing.h
 *  The intensity map J that the region force of the polar contour acts on: the B-scan's
 *  grey levels with the log compression undone (power or envelope) and Gaussian-smoothed.
 *  Smoothing the power rather than its log removes the edge bias of log-compressed
 *  speckle (../shared/method.md, "Pitfalls"): the mean power is the echogenicity map
 *  convolved with |PSF|², so its half-way level sits on the true boundary.
 *  The maps can be computed on a region of interest only (the band the tracked contour
 *  reads), and J on a grid coarser than the pixels when the smoothing is wide, so that the
 *  cost of a tracking update does not grow with the frame's size. */
#include <vector>

#include <opencv2/core.hpp>

#include "usvs/BScan.h"
#include "usvs/Config.h"

namespace usvs {

/** The smoothed intensity J on a grid of nodes every `step` px of the B-scan: node (i, j)
 *  is the centre (k i + (k − 1)/2, k j + (k − 1)/2) [px] of the k × k block of pixels it
 *  averages (k = step); read between nodes by bilinear interpolation. */
struct SmoothedMap {
  cv::Mat1f pixels;        ///< J at the nodes, ⌊height/k⌋ × ⌊width/k⌋
  ImageGeometry geometry;  ///< the B-scan's
  int step = 1;            ///< k: node spacing [px]

  SmoothedMap() = default;
  /** Zero at every pixel of \p g, one node per pixel. */
  explicit SmoothedMap(const ImageGeometry& g) : pixels(g.height, g.width, 0.f), geometry(g) {}
  SmoothedMap(cv::Mat1f nodes, const ImageGeometry& g, int k = 1) : pixels(std::move(nodes)), geometry(g), step(k) {}

  /** J at pixel position (u, v) [px], clamped to the nodes. */
  double at(double u, double v) const;
};

/** The intensity maps of one B-scan: what the contour reads. */
struct IntensityMaps {
  FloatImage linear;     ///< P: the grey levels mapped to intensity, unsmoothed (the edge fit's data)
  SmoothedMap smoothed;  ///< J: P smoothed by a Gaussian of σ = smoothing_px (the region force's)
  cv::Mat1b scan;        ///< the B-scan's scan region (BScan::scan; empty: every pixel): nothing outside acts
  /** The pixels where P and J hold this frame's values; empty: the whole frame. Outside it
   *  they hold an earlier frame's, or nothing. */
  cv::Rect region;
  cv::Mat1b grey;  ///< g: the B-scan's grey levels (P = LUT(g), increasing: the ranks of P are those of g)

  /** Whether P and J hold this frame's values on the pixels of \p r. */
  bool covers(const cv::Rect& r) const { return region.empty() || (region & r) == r; }
};

/** Turns B-scans into intensity maps, reusing its buffers (no allocation per frame of
 *  equal size). Grey level g ∈ 0..255 maps to
 *    power:    P = 10^(D·(g/255 − 1)/10)  (D = dynamic_range_db; P = 1 at white)
 *    envelope: P = 10^(D·(g/255 − 1)/20)
 *    log:      P = g
 *  then J is P smoothed by a Gaussian of σ = smoothing_px. With a scan region M, the
 *  smoothing is normalised to it, J = G∗(M·P) / G∗M on M, so that no pixel outside the scan
 *  reaches J; J = 0 outside.
 *  For σ ≥ 4 px, J is computed on nodes every k = ⌊σ/2⌋ px (SmoothedMap): the means of the
 *  k × k blocks of P (variance k²/12 px² per axis) smoothed by a Gaussian of
 *  σ_k = √(σ² − k²/12)/k nodes, so that the total blur keeps the variance σ²; between
 *  nodes J varies over σ_k ≥ 2 nodes, and bilinear reading is exact at the half-way level of
 *  a straight edge (J'' = 0 there). */
class Preprocessor {
 public:
  explicit Preprocessor(const ContourParameters& config);

  /** The intensity maps of \p image on the pixels of \p roi (clipped to the image; empty: the
   *  whole frame): a reference to the internal buffers, valid until the next call. On the
   *  region, P and J are those of the whole frame (the smoothing reads the pixels around it). */
  const IntensityMaps& intensity(const BScan& image, const cv::Rect& roi = cv::Rect());

  /** Taps of each of the two 1-D passes of the smoothing on the nodes: round(8σ_k + 1), made
   *  odd (the Gaussian cut at ±4σ_k); 1 without smoothing. */
  int kernelTaps() const { return taps_; }
  /** k: the spacing of J's nodes [px] (1: one node per pixel). */
  int gridStep() const { return step_; }

 private:
  /** P on the pixels of \p r: the look-up table, zero outside the scan. */
  void mapLinear(const BScan& image, const cv::Rect& r);
  /** k > 1: P on the pixels of the k × k blocks of \p nodes, and in one pass the blocks' means
   *  of P and, with a scan region, of M (1 in the scan, 0 outside) on those nodes. */
  void blockMeans(const BScan& image, const cv::Rect& nodes);
  /** J on the nodes of \p nodes from the block means (k > 1) or P (k = 1) on \p padded ⊇ nodes
   *  grown by the kernel's radius (clipped to the grid). */
  void smooth(const BScan& image, const cv::Rect& nodes, const cv::Rect& padded);

  cv::Mat1f lut_;     ///< 1 × 256: grey level → linear intensity
  bool grey_levels_;  ///< intensity log: P = g
  IntensityMaps maps_;
  int step_;        ///< k
  double sigma_k_;  ///< σ_k: the Gaussian on the nodes [nodes]
  int taps_;
  cv::Mat1f blocks_;                              ///< k > 1: the means of P over the k × k blocks, on the nodes
  cv::Mat1f mask_, mask_blocks_, mask_smoothed_;  ///< M (k = 1), its block means (k > 1) and G∗M, with a scan region
  std::vector<float> sums_;                       ///< blockMeans: the column sums of P, then of M, over a row of nodes
};

/** Contrast [dB] between two mean intensities \p a, \p b of a map made by a Preprocessor
 *  of \p config (> 0 when a > b): 10 log10(a/b) for power, 20 log10(a/b) for envelope,
 *  (a − b)·D/255 for grey levels. */
double contrastDb(const ContourParameters& config, double a, double b);

}  // namespace usvs
