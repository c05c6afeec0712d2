#pragma once
/** \file ElevationDither.h
 *  The elevation motion added to the command while the online normal estimate
 *  (OnlineNormalModel.h) has directions on its fallback: without out-of-plane motion a
 *  contour tells nothing about the surface's slope, and with the fallback normals L has no
 *  out-of-plane columns, so the servo alone would never move the plane out of itself.
 *
 *  (1) v_z(t) = s·A·2πf·sin(2πf·t), t the time spent dithering [s], A the amplitude [m],
 *      f the frequency [Hz]: the plane starts at rest and moves to s·2A and back, along the
 *      probe's z axis (elevation), at most A·2πf fast;
 *  (2) the side s = ±1: +1 at first; after the first kDecisionFrames dithered frames, the
 *      side where the section's area a grows, or, when the contour then lies within
 *      kBorderMarginPx of the image border, the side where it shrinks. Near the tip of an
 *      object the area falls steeply with elevation, and a dither towards the tip loses the
 *      section within a few frames; a section that already reaches the border leaves the
 *      image if it grows. Elsewhere the choice is immaterial. A turn restarts
 *      t, so that the plane sweeps the new side from rest (v_z steps down by at most
 *      A·2πf·sin(2πf·(kDecisionFrames − 1)·dt), 1.2 mm/s by default, and the plane keeps the
 *      ≤ 0.1 mm it moved towards the old side). */
#include "usvs/Config.h"

namespace usvs {

class ElevationDither {
 public:
  /** Dithered frames after which the side is chosen (2). */
  static constexpr int kDecisionFrames = 4;
  /** The dithered frame whose area the decision compares with: the first one tracked from
   *  a previous contour (the first frame's contour is a cold start, biased differently). */
  static constexpr int kReferenceFrame = 1;
  /** Distance [px] of the contour to the image border below which (2) shrinks the section. */
  static constexpr double kBorderMarginPx = 10.0;

  /** \param config amplitude excitation_m [m] and frequency excitation_hz [Hz]
   *  \param dt sampling period [s] */
  ElevationDither(const OnlineModelConfig& config, double dt);

  /** v_z of (1) [m/s] for the next dithered frame, whose section has area \p a [m²] and
   *  whose contour lies \p border_px [px] from the image border at the nearest (both used
   *  for the choice (2)); advances t by dt. */
  double next(double a, double border_px);

  /** The side s of (2). */
  double side() const { return side_; }

 private:
  double amplitude_m_, frequency_hz_, dt_;
  double side_ = 1.0;
  int frames_ = 0;  ///< dithered frames since the start or the decision
  bool decided_ = false;
  double a0_ = 0.0;  ///< the area at the first dithered frame [m²]
};

}  // namespace usvs
