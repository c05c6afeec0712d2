#pragma once
/** \file SpeckleSimulator.h
 *  The convolution model of B-mode formation (../shared/method.md, "Simulated B-mode
 *  volume"): dense complex Gaussian scatterers scaled by an echogenicity map, convolved
 *  with a separable PSF, envelope, depth attenuation with TGC, log compression to 8 bits.
 *  The PSF axes are the volume axes: axial = world y, lateral = x, elevation = z. */
#include <complex>
#include <cstdint>
#include <functional>
#include <vector>

#include "usvs/Config.h"
#include "usvs/ObjectShape.h"
#include "usvs/Volume.h"

namespace usvs {

/** Called with the fraction done, in [0, 1], during long steps. */
using Progress = std::function<void(double fraction)>;

/** The separable PSF sampled on the voxel grid, each factor of unit energy Σ|h|² = 1. */
struct PointSpreadFunction {
  std::vector<std::complex<float>> axial;  ///< analytic Gaussian-modulated pulse along y
  std::vector<float> lateral;              ///< Gaussian along x
  std::vector<float> elevation;            ///< Gaussian along z

  /** Samples the PSF of \p us on voxels of size \p voxel_m, to ±3.5 σ. */
  static PointSpreadFunction sampled(const UltrasoundConfig& us, const Eigen::Vector3d& voxel_m);
  /** −6 dB (half-amplitude) axial width of the pulse envelope [m]:
   *  c · 0.8825 / (2 · B · f0) for a Gaussian envelope of −6 dB fractional bandwidth B. */
  static double axialFwhm(const UltrasoundConfig& us);
};

/** The grid of a synthetic volume: voxel_m spacing over [min_m, max_m]. */
VolumeGeometry syntheticGeometry(const VolumeConfig& config);

/** Grey level of an envelope amplitude A (unit RMS for 0 dB tissue):
 *  255 · (20 log10 A − (top − DR)) / DR, clipped to [0, 255]. */
std::uint8_t logCompress(double amplitude, const UltrasoundConfig& us);
/** The envelope amplitude of a grey level (inverse of logCompress inside the range). */
double logExpand(double gray, const UltrasoundConfig& us);

/** Contrast-to-noise ratio of the object against the background in the log-compressed
 *  image, |Δ echogenicity| / sqrt(2 · 5.57²), when both lie inside the display range:
 *  5.57 dB is the log-domain std of fully developed speckle. */
double expectedCnr(const UltrasoundConfig& us);

/** Builds the B-mode volume of \p object (null: homogeneous background) on \p geometry.
 *  Deterministic for a given seed. Memory: the volume plus a few slices of complex field. */
Volume simulateBMode(const ObjectShape* object, const UltrasoundConfig& us, const VolumeGeometry& geometry,
                     std::uint64_t seed, const Progress& progress = {});

}  // namespace usvs
