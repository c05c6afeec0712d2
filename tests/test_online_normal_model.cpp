/** Tests of the online surface-normal estimate (OnlineNormalModel.h): convergence to the
 *  true normals of an exact ellipsoid along a known probe path, with and without
 *  segmentation noise; the fallback of a still probe or of in-plane motion; finiteness on
 *  degenerate contours; and the interaction matrix it gives against the exact model's. */
#include <cmath>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "usvs/Ellipsoid.h"
#include "usvs/InteractionMatrix.h"
#include "usvs/OnlineNormalModel.h"
#include "usvs/Pose.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {
namespace {

constexpr int kDirections = 64;  ///< N, the contour samples of the tracker
constexpr double kRate = 25.0;   ///< frames per second
constexpr double kDeg = M_PI / 180;
/** Object size [m] that makes L's rotation columns comparable with its translation columns. */
constexpr double kLength = 0.02;

/** The brief's object: semi-axes (20, 12, 10) mm centred at (0, 40, 0) mm, slightly tilted. */
Ellipsoid object() {
  const Eigen::Matrix3d wRo = toEigen(vpRotationMatrix(vpThetaUVector(0.1, -0.2, 0.3)));
  return Ellipsoid({0.0, 0.040, 0.0}, {0.020, 0.012, 0.010}, wRo);
}

/** The section's boundary on the rays θ_n = 2πn/N about its centre, as PolarContour samples it:
 *  ρ(θ) = (cos²(θ − θe)/A² + sin²(θ − θe)/B²)^(−1/2). */
std::vector<Eigen::Vector2d> polarContour(const Ellipse& e, int n = kDirections) {
  std::vector<Eigen::Vector2d> xy;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * M_PI * k / n;
    const double c = std::cos(t - e.theta) / e.A, s = std::sin(t - e.theta) / e.B;
    xy.push_back(e.center + Eigen::Vector2d(std::cos(t), std::sin(t)) / std::sqrt(c * c + s * s));
  }
  return xy;
}

/** A pose like the configs' default desired pose, tilted by (4, −6, 0)°, 3 mm off the
 *  object's centre in elevation: along the path below the sections keep B ≥ 5 mm and the
 *  true normals are 1–77° (mean 44°) out of the image plane. */
vpHomogeneousMatrix basePose() { return vpHomogeneousMatrix(0.0, 0.005, 0.003, 4 * kDeg, -6 * kDeg, 0.0); }

/** Frame k of a probe path about basePose(), motion expressed in the probe frame: elevation
 *  ±2 mm at 0.4 Hz, tilts ±3° about x (0.3 Hz) and y (0.5 Hz), plus an in-plane drift
 *  (±1 mm lateral, ±2° about z) that moves the contour in the image. */
vpHomogeneousMatrix sinusoidalPose(int k) {
  const double t = k / kRate;
  const double dz = 0.002 * std::sin(2 * M_PI * 0.4 * t);
  const double rx = 3 * kDeg * std::sin(2 * M_PI * 0.3 * t + 0.5);
  const double ry = 3 * kDeg * std::sin(2 * M_PI * 0.5 * t);
  const double dx = 0.001 * std::sin(2 * M_PI * 0.2 * t);
  const double rz = 2 * kDeg * std::sin(2 * M_PI * 0.25 * t + 1.0);
  return basePose() * vpHomogeneousMatrix(dx, 0.0, dz, rx, ry, rz);
}

/** The exact contour at wMp, each coordinate with Gaussian noise of \p sigma_m [m]. */
std::vector<Eigen::Vector2d> contourAt(const Ellipsoid& e, const vpHomogeneousMatrix& wMp, double sigma_m,
                                       std::mt19937& rng) {
  const auto section = e.section(wMp);
  EXPECT_TRUE(section.has_value());
  std::vector<Eigen::Vector2d> xy = polarContour(*section);
  std::normal_distribution<double> noise(0.0, sigma_m);
  if (sigma_m > 0)
    for (Eigen::Vector2d& p : xy) p += Eigen::Vector2d(noise(rng), noise(rng));
  return xy;
}

/** Per row, ‖(L − L_ref) D‖ / ‖L_ref D‖, D = diag(1, 1, 1, 1/ℓ, 1/ℓ, 1/ℓ) scaling the rotation
 *  columns by the object size. The normals only enter the out-of-plane columns (vz, ωx, ωy),
 *  so this is the error they cause, relative to the row's own scale: for a and l1, which
 *  have no in-plane entries, the out-of-plane columns alone; for xg, yg and α the in-plane
 *  entries (eq. 3) set the scale, their out-of-plane entries being small differences of
 *  large contour integrals (zero for α and vz, parallel sections of an ellipsoid being
 *  homothetic) that no estimate can match in relative terms. */
Eigen::Matrix<double, 5, 1> rowError(const FeaturesInteraction& L, const FeaturesInteraction& L_ref) {
  Eigen::Matrix<double, 6, 1> d;
  d << 1, 1, 1, 1 / kLength, 1 / kLength, 1 / kLength;
  const FeaturesInteraction diff = (L - L_ref) * d.asDiagonal(), ref = L_ref * d.asDiagonal();
  return diff.rowwise().norm().cwiseQuotient(ref.rowwise().norm());
}

/** Whether every direction has a finite normal, unit or zero. */
::testing::AssertionResult finiteUnitOrZero(const OnlineNormalModel& model) {
  for (std::size_t n = 0; n < model.directions(); ++n) {
    const Eigen::Vector3d v = model.normal(Eigen::Vector3d::Zero(), n);
    if (!v.allFinite() || (v.norm() != 0.0 && std::abs(v.norm() - 1.0) > 1e-12))
      return ::testing::AssertionFailure() << "direction " << n << ": normal " << v.transpose();
  }
  return ::testing::AssertionSuccess();
}

/** The estimate's config with the slope smoothing (9) \p s [samples]. */
OnlineModelConfig smoothing(double s) {
  OnlineModelConfig c;
  c.slope_smoothing = s;
  return c;
}

/** Runs the estimate along sinusoidalPose() for \p frames frames and checks from \p burn_in on
 *  that every direction is estimated, the mean angle error to the true normals is below 5°
 *  (15° for any one direction) and L's rows are within \p max_row_error of the exact model's
 *  (rowError()); prints the convergence every 5 frames. */
void expectConvergence(double sigma_m, int frames, int burn_in, const OnlineModelConfig& config, double max_row_error) {
  const Ellipsoid e = object();
  const EllipsoidNormalModel truth(e);
  OnlineNormalModel model(config);
  std::mt19937 rng(20100601u);
  std::cout << "noise " << sigma_m * 1e3 << " mm, slope smoothing " << config.slope_smoothing
            << "\n frame  mean_err_deg  fallback  keyframes  "
            << "L_row_err (xg yg alpha a l1)\n";
  double worst = 0.0;
  Eigen::Matrix<double, 5, 1> worst_L = Eigen::Matrix<double, 5, 1>::Zero();
  for (int k = 0; k < frames; ++k) {
    const vpHomogeneousMatrix wMp = sinusoidalPose(k);
    const std::vector<Eigen::Vector2d> xy = contourAt(e, wMp, sigma_m, rng);
    model.update(xy, wMp);
    ASSERT_TRUE(finiteUnitOrZero(model)) << "frame " << k;
    const double error_deg = meanAngleError(model, truth, xy, wMp) / kDeg;
    const FeaturesInteraction L = interactionMatrix(xy, wMp, model).L;
    const FeaturesInteraction L_ref = interactionMatrix(xy, wMp, truth).L;
    ASSERT_TRUE(L.allFinite()) << "frame " << k << "\n" << L;
    const Eigen::Matrix<double, 5, 1> row_error = rowError(L, L_ref);
    if (k % 5 == 0 || k == frames - 1)
      std::cout << std::setw(6) << k << std::setw(14) << std::setprecision(3) << error_deg << std::setw(10)
                << model.fallbackCount() << std::setw(11) << model.keyframes() << "   " << row_error.transpose()
                << '\n';
    if (k == 0) {
      // The fallback's error: what a cylinder model costs here, so that 5° is a real bar.
      EXPECT_EQ(model.fallbackCount(), static_cast<std::size_t>(kDirections));
      EXPECT_GT(error_deg, 10.0);
    }
    if (k < burn_in) continue;
    worst = std::max(worst, error_deg);
    worst_L = worst_L.cwiseMax(row_error);
    EXPECT_LT(error_deg, 5.0) << "frame " << k << ", fallback directions " << model.fallbackCount();
    EXPECT_EQ(model.fallbackCount(), 0u) << "frame " << k;
    for (std::size_t n = 0; n < model.directions(); ++n) {
      const Eigen::Vector3d wP = transformPoint(wMp, {xy[n].x(), xy[n].y(), 0.0});
      const double angle = std::acos(std::min(1.0, std::abs(model.normal(wP, n).dot(truth.normal(wP, n))))) / kDeg;
      EXPECT_LT(angle, 15.0) << "frame " << k << ", direction " << n;
    }
    // On a noisy contour α's out-of-plane entries are noise themselves: with the exact normals
    // L_α,vz jumps between −1.5 and 0.8 from one frame to the next (row scale 50). α is then
    // printed, not judged.
    Eigen::Matrix<double, 5, 1> checked = row_error;
    if (sigma_m > 0) checked(2) = 0.0;
    EXPECT_LT(checked.maxCoeff(), max_row_error)
        << "frame " << k << ", rows (xg yg alpha a l1) " << row_error.transpose() << "\nL\n"
        << L << "\nL_exact\n"
        << L_ref;
  }
  std::cout << "worst mean angle error from frame " << burn_in << ": " << worst
            << " deg; worst L row errors: " << worst_L.transpose() << '\n';
}

/** The local fits alone (no slope smoothing): L within 10 % of the exact model's. */
TEST(OnlineNormalModel, ConvergesToTheTrueNormalsOfAnExactEllipsoid) {
  expectConvergence(0.0, 100, 25, smoothing(0), 0.10);
}

TEST(OnlineNormalModel, ConvergesWithSegmentationNoise) { expectConvergence(0.05e-3, 100, 25, smoothing(0), 0.10); }

/** With the default slope smoothing (9), s = 8 samples: the normals still within 5° on average,
 *  but an ellipsoid's section has slopes with a strong second harmonic, which (9) keeps at
 *  29 %: L's l1 row moves by up to 26 % and the xg and yg rows by 13 % (measured, noise-free
 *  and noisy: l1 23 and 26 %, yg 12 and 13 %).
 *  The price of the smoothing that makes the lobed heart converge (README, "Servoing
 *  without a model"). */
TEST(OnlineNormalModel, ConvergesWithTheDefaultSlopeSmoothing) {
  ASSERT_EQ(OnlineModelConfig().slope_smoothing, 8.0);
  expectConvergence(0.0, 100, 25, OnlineModelConfig(), 0.30);
  expectConvergence(0.05e-3, 100, 25, OnlineModelConfig(), 0.30);
}

/** Slope of direction n of \p model in the probe frame: tan of its normal's angle out of the
 *  image plane, n_z / ‖(n_x, n_y)‖, and the in-plane unit direction of the normal. */
std::pair<double, Eigen::Vector2d> slope(const OnlineNormalModel& model, std::size_t n,
                                         const vpHomogeneousMatrix& wMp) {
  const Eigen::Vector3d p = toEigen(wMp.getRotationMatrix()).transpose() * model.normal(Eigen::Vector3d::Zero(), n);
  return {p.z() / p.head<2>().norm(), p.head<2>().normalized()};
}

/** (9) with a window wider than the contour (s = 1000 samples: nearly equal weights over
 *  (N − 1)/2 directions on each side): every direction keeps the in-plane direction of its
 *  normal, and the slopes, 0.14–1.0 in tan along this section, become nearly one value, their
 *  average. */
TEST(OnlineNormalModel, SlopeSmoothingAveragesTheSlopesAndKeepsTheInPlaneNormal) {
  const Ellipsoid e = object();
  OnlineNormalModel raw(smoothing(0)), smoothed(smoothing(1000));
  std::mt19937 rng(1);
  vpHomogeneousMatrix wMp;
  for (int k = 0; k < 60; ++k) {
    wMp = sinusoidalPose(k);
    const std::vector<Eigen::Vector2d> xy = contourAt(e, wMp, 0.0, rng);
    raw.update(xy, wMp);
    smoothed.update(xy, wMp);
  }
  ASSERT_EQ(raw.fallbackCount(), 0u);
  double raw_min = 1e9, raw_max = -1e9, smooth_min = 1e9, smooth_max = -1e9, raw_mean = 0.0, smooth_mean = 0.0;
  for (std::size_t n = 0; n < raw.directions(); ++n) {
    const auto [t_raw, d_raw] = slope(raw, n, wMp);
    const auto [t_smooth, d_smooth] = slope(smoothed, n, wMp);
    EXPECT_NEAR(d_raw.dot(d_smooth), 1.0, 1e-12) << "direction " << n;
    raw_min = std::min(raw_min, t_raw), raw_max = std::max(raw_max, t_raw);
    smooth_min = std::min(smooth_min, t_smooth), smooth_max = std::max(smooth_max, t_smooth);
    raw_mean += t_raw / double(raw.directions()), smooth_mean += t_smooth / double(raw.directions());
  }
  std::cout << "tan of the slope: raw " << raw_min << " .. " << raw_max << " (mean " << raw_mean << "), smoothed "
            << smooth_min << " .. " << smooth_max << " (mean " << smooth_mean << ")\n";
  EXPECT_GT(raw_max - raw_min, 0.5);
  EXPECT_LT(smooth_max - smooth_min, 0.1 * (raw_max - raw_min));
  EXPECT_NEAR(smooth_mean, raw_mean, 0.15 * std::abs(raw_mean));
}

/** The fallback (7) of a direction: in the image plane, perpendicular to the contour chord,
 *  pointing away from the contour's centroid. */
void expectFallback(const OnlineNormalModel& model, const std::vector<Eigen::Vector2d>& xy,
                    const vpHomogeneousMatrix& wMp, int frame) {
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : xy) centroid += p / static_cast<double>(xy.size());
  const std::size_t N = xy.size();
  for (std::size_t n = 0; n < N; ++n) {
    const Eigen::Vector3d pn = wRp.transpose() * model.normal(Eigen::Vector3d::Zero(), n);
    const Eigen::Vector2d chord = xy[(n + 1) % N] - xy[(n + N - 1) % N];
    EXPECT_FALSE(model.converged(n)) << "frame " << frame << ", direction " << n;
    EXPECT_NEAR(pn.norm(), 1.0, 1e-12) << "frame " << frame << ", direction " << n;
    EXPECT_NEAR(pn.z(), 0.0, 1e-12) << "frame " << frame << ", direction " << n;
    EXPECT_NEAR(pn.head<2>().dot(chord.normalized()), 0.0, 1e-12) << "frame " << frame << ", direction " << n;
    EXPECT_GT(pn.head<2>().dot(xy[n] - centroid), 0.0) << "frame " << frame << ", direction " << n;
  }
}

TEST(OnlineNormalModel, StillProbeFallsBackAndStaysFinite) {
  const Ellipsoid e = object();
  OnlineNormalModel model;
  std::mt19937 rng(7u);
  const vpHomogeneousMatrix wMp = basePose();
  for (int k = 0; k < 100; ++k) {
    const std::vector<Eigen::Vector2d> xy = contourAt(e, wMp, 0.05e-3, rng);
    model.update(xy, wMp);
    ASSERT_TRUE(finiteUnitOrZero(model)) << "frame " << k;
    EXPECT_EQ(model.fallbackCount(), static_cast<std::size_t>(kDirections)) << "frame " << k;
    expectFallback(model, xy, wMp, k);
    for (std::size_t n = 0; n < model.directions(); ++n)
      EXPECT_LT(model.excitation(n), model.config().min_excitation_m) << "frame " << k << ", direction " << n;
  }
  EXPECT_EQ(model.keyframes(), 1u);  // in-plane noise does not move the plane: no new key frame
}

TEST(OnlineNormalModel, InPlaneMotionAloneGivesNoExcitation) {
  const Ellipsoid e = object();
  OnlineNormalModel model;
  std::mt19937 rng(8u);
  for (int k = 0; k < 100; ++k) {
    const double t = k / kRate;
    const vpHomogeneousMatrix wMp =
        basePose() * vpHomogeneousMatrix(0.003 * std::sin(2 * M_PI * 0.5 * t), 0.002 * std::sin(2 * M_PI * 0.3 * t),
                                         0.0, 0.0, 0.0, 10 * kDeg * std::sin(2 * M_PI * 0.4 * t));
    const std::vector<Eigen::Vector2d> xy = contourAt(e, wMp, 0.0, rng);
    model.update(xy, wMp);
    ASSERT_TRUE(finiteUnitOrZero(model)) << "frame " << k;
    EXPECT_EQ(model.fallbackCount(), static_cast<std::size_t>(kDirections)) << "frame " << k;
  }
}

TEST(OnlineNormalModel, FallbackGivesAFiniteLWithoutOutOfPlaneTerms) {
  const Ellipsoid e = object();
  OnlineNormalModel model;
  std::mt19937 rng(9u);
  const vpHomogeneousMatrix wMp = basePose();
  const std::vector<Eigen::Vector2d> xy = contourAt(e, wMp, 0.0, rng);
  model.update(xy, wMp);
  ASSERT_EQ(model.fallbackCount(), static_cast<std::size_t>(kDirections));
  const Interaction online = interactionMatrix(xy, wMp, model);
  const FeaturesInteraction L_exact = interactionMatrix(xy, wMp, EllipsoidNormalModel(e)).L;
  ASSERT_TRUE(online.L.allFinite()) << online.L;
  EXPECT_EQ(online.diagnostics.grazing_points, 0u);
  // nz = 0: Kx = Ky = 0, so vz, ωx, ωy move nothing; the in-plane columns do not use normals.
  EXPECT_LE(online.L.middleCols<3>(2).cwiseAbs().maxCoeff(), 1e-12) << online.L;
  for (int c : {0, 1, 5}) EXPECT_LE((online.L.col(c) - L_exact.col(c)).norm(), 1e-12 * L_exact.col(c).norm()) << c;
}

TEST(OnlineNormalModel, HoldsItsEstimateWhenTheProbeStops) {
  const Ellipsoid e = object();
  const EllipsoidNormalModel truth(e);
  OnlineNormalModel model;
  std::mt19937 rng(10u);
  const int moving = 50;
  for (int k = 0; k < moving; ++k) {
    const vpHomogeneousMatrix wMp = sinusoidalPose(k);
    model.update(contourAt(e, wMp, 0.05e-3, rng), wMp);
  }
  const std::size_t keyframes = model.keyframes();
  const vpHomogeneousMatrix still = sinusoidalPose(moving - 1);
  for (int k = 0; k < 100; ++k) {
    const std::vector<Eigen::Vector2d> xy = contourAt(e, still, 0.05e-3, rng);
    model.update(xy, still);
    ASSERT_TRUE(finiteUnitOrZero(model)) << "still frame " << k;
    EXPECT_EQ(model.fallbackCount(), 0u) << "still frame " << k;
    EXPECT_LT(meanAngleError(model, truth, xy, still) / kDeg, 5.0) << "still frame " << k;
  }
  EXPECT_EQ(model.keyframes(), keyframes);
}

TEST(OnlineNormalModel, DegenerateContoursGiveFiniteNormals) {
  OnlineNormalModel model;
  const vpHomogeneousMatrix wMp = basePose();
  // Every point at one place: no tangent anywhere, so no normal (zero), and no NaN.
  model.update(std::vector<Eigen::Vector2d>(kDirections, Eigen::Vector2d(0.001, 0.04)), wMp);
  ASSERT_TRUE(finiteUnitOrZero(model));
  EXPECT_EQ(model.fallbackCount(), static_cast<std::size_t>(kDirections));
  EXPECT_EQ(model.normal(Eigen::Vector3d::Zero(), 0), Eigen::Vector3d::Zero());
  // A real contour with runs of coincident points, then collinear points, on a moving probe.
  std::mt19937 rng(11u);
  const Ellipsoid e = object();
  for (int k = 0; k < 60; ++k) {
    const vpHomogeneousMatrix pose = sinusoidalPose(k);
    std::vector<Eigen::Vector2d> xy = contourAt(e, pose, 0.0, rng);
    for (int n = 10; n < 14; ++n) xy[n] = xy[9];
    for (int n = 30; n < 40; ++n) xy[n] = xy[29] + (n - 29) * 1e-4 * Eigen::Vector2d(1, 0);
    model.update(xy, pose);
    ASSERT_TRUE(finiteUnitOrZero(model)) << "frame " << k;
    ASSERT_TRUE(interactionMatrix(xy, pose, model).L.allFinite()) << "frame " << k;
  }
}

TEST(OnlineNormalModel, RejectsBadInputAndForgetsOnANewSampling) {
  OnlineNormalModel model;
  const vpHomogeneousMatrix wMp = basePose();
  EXPECT_THROW(model.update({{0, 0.03}, {0.01, 0.03}, {0.0, 0.04}, {0.01, 0.04}}, wMp), std::invalid_argument);
  std::mt19937 rng(12u);
  const Ellipsoid e = object();
  std::vector<Eigen::Vector2d> xy = contourAt(e, wMp, 0.0, rng);
  xy[5].x() = std::nan("");
  EXPECT_THROW(model.update(xy, wMp), std::invalid_argument);
  for (int k = 0; k < 40; ++k) model.update(contourAt(e, sinusoidalPose(k), 0.0, rng), sinusoidalPose(k));
  EXPECT_GT(model.keyframes(), 1u);
  model.update(polarContour(*e.section(wMp), 48), wMp);
  EXPECT_EQ(model.keyframes(), 1u);
  EXPECT_EQ(model.directions(), 48u);
  EXPECT_EQ(model.fallbackCount(), 48u);
  model.reset();
  EXPECT_EQ(model.directions(), 0u);
  EXPECT_EQ(model.normal(Eigen::Vector3d::Zero(), 0), Eigen::Vector3d::Zero());
}

TEST(OnlineModelConfig, ValidateNamesTheFieldOutOfRange) {
  auto message = [](const OnlineModelConfig& c) {
    try {
      validate(c);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(OnlineModelConfig()), "");
  OnlineModelConfig c;
  c.forgetting_factor = 1.5;
  EXPECT_NE(message(c).find("forgetting_factor"), std::string::npos);
  c = OnlineModelConfig();
  c.neighbours = 0;
  EXPECT_NE(message(c).find("neighbours"), std::string::npos);
  c = OnlineModelConfig();
  c.min_excitation_m = 0.0;
  EXPECT_NE(message(c).find("min_excitation_m"), std::string::npos);
  c = OnlineModelConfig();
  c.slope_smoothing = -1.0;
  EXPECT_NE(message(c).find("slope_smoothing"), std::string::npos);
  c = OnlineModelConfig();
  c.robust_threshold_m = -1.0;
  EXPECT_NE(message(c).find("robust_threshold_m"), std::string::npos);
  EXPECT_THROW(OnlineNormalModel{c}, std::invalid_argument);
}

}  // namespace
}  // namespace usvs
