#pragma once
/** \file ContourInitialisation.h
 *  The automatic initial circle of the polar contour on a first frame, for either
 *  contrast (dark object in bright speckle, bright tissue in dark water). */
#include <optional>
#include <string>
#include <vector>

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
 *  1. Gaussian smoothing of the grey levels (σ = init_smoothing_px). The void: the black
 *     (grey level 0) regions that touch the image border, i.e. the parts of the plane
 *     outside the scanned volume, or an anechoic medium. The scene is an object in an
 *     anechoic medium when contour.contrast is bright, or auto and the void holds over half
 *     of the image; otherwise an object in tissue;
 *  2. two classes by Otsu's threshold. In an anechoic medium: of the smoothed grey levels.
 *     In tissue: the void and a rim of 2⌈σ⌉ + 1 px around it are left out (so is the blur of
 *     its edge), and Otsu runs on the smoothed grey levels divided by their depth profile:
 *     the gain left by attenuation and time-gain compensation varies with depth and would
 *     otherwise split the tissue by depth instead of the object from the tissue. The profile
 *     is a quantile of each row's remaining grey levels, smoothed across rows (σ = 16 px):
 *     the 70th percentile for the dark class, the 30th for the bright one, so that an object
 *     may fill up to 70 % of a row without being taken for the tissue;
 *  3. the dark class and the bright class, or only the one that contour.contrast names,
 *     opened by a 5 × 5 ellipse; their connected components; components smaller than a
 *     disc of radius 2·min_radius_px are ignored;
 *  4. the frame: the image border and, in tissue, the rim of the void. A component with at
 *     most 2 % of its outline on the frame beats any other (the background holds the
 *     frame, and a contour that reaches it fails); among those, the score
 *     area · (1 − b)² / (1 + (d/R)²) wins, b the share of the outline on the frame, d the
 *     distance of the centroid to the image centre, R half the smaller image side;
 *  5. the circle at its centroid with its equivalent radius √(area/π).
 *  \return nothing when no component qualifies; \p why then says so. */
std::optional<Circle> automaticInitialCircle(const BScan& image, const ContourParameters& config, std::string* why);

/** The initial circle about a user's click \p seed_px (a point inside the object) in
 *  \p image: its radius is the median over 32 rays from the seed of the radius of each
 *  ray's edge. Along a ray, on the grey levels smoothed by σ = init_smoothing_px, the edge is
 *  at the radius r that best splits the profile in two (the largest |m_out − m_in|·√(r·w)/(r + w),
 *  the standardised step between the mean m_in over [0, r] and m_out over [r, r + w], w =
 *  band_px), of the polarity of contour.contrast (auto: the one of most rays). Rays stop at the
 *  image border and where the scan ends (BScan::scan). The circle's radius is 0.8 of that
 *  median, so that it starts inside the object, and at least min_radius_px.
 *  \return nothing when the seed lies outside the image or the scan, or no ray sees an edge;
 *  \p why then says so. */
std::optional<Circle> seedCircle(const BScan& image, const ContourParameters& config, const Eigen::Vector2d& seed_px,
                                 std::string* why);

/** The initial circle of a user's seed circle (\p centre_px, \p radius_px) [px]: as given, its
 *  radius raised to min_radius_px, below which the curve would stop `collapsed` before its first
 *  step (a small circle drawn on fine pixels: 0.6 mm is 10 px at 0.06 mm). */
Circle userCircle(const Eigen::Vector2d& centre_px, double radius_px, const ContourParameters& config);

/** The initial circle of contour.teach_seed_px: [u, v, r] [px] as userCircle() gives it, or
 *  [u, v] with its radius estimated in \p image (seedCircle()).
 *  \throws InputError naming \p source_file's contour.teach_seed_px when no edge is found
 *  around [u, v]. */
Circle teachSeedCircle(const BScan& image, const ContourParameters& config, const std::vector<double>& seed_px,
                       const std::string& source_file);

}  // namespace usvs
