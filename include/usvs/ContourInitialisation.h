#pragma once
/** \file ContourInitialisation.h
 *  The automatic initial circle of the polar contour on a first frame, for either
 *  contrast (dark object in bright speckle, bright tissue in dark water). */
#include <optional>
#include <string>

#include <Eigen/Core>

#include "usvs/BScan.h"
#include "usvs/Config.h"

namespace usvs {

/** A circle in pixel coordinates. */
struct Circle {
  Eigen::Vector2d centre_px{0, 0};
  double radius_px = 0;
};

/** The initial circle of the object in \p image. Rule:
 *  1. Gaussian smoothing of the grey levels (σ = init_smoothing_px), Otsu threshold;
 *  2. the dark class (below) and the bright class (above), or only the one that
 *     contour.contrast names, opened by a 5 × 5 ellipse; their connected components;
 *  3. the score area · (1 − b)² / (1 + (d/R)²) of each component, b the share of the
 *     image's border pixels it holds (the background holds most of them), d the distance
 *     of its centroid to the image centre, R half the smaller image side: the largest
 *     component nearest the centre that is not the background wins; components smaller
 *     than a disc of radius 2·min_radius_px are ignored;
 *  4. the circle at its centroid with its equivalent radius √(area/π).
 *  \return nothing when no component qualifies; \p why then says so. */
std::optional<Circle> automaticInitialCircle(const BScan& image, const ContourConfig& config, std::string* why);

}  // namespace usvs
