/** Tests of the sixth feature ς (skewInvariant(), L_skew(), docs/sixth_feature.md): its
 *  interaction row, with the five others, against central finite differences on SE(3) of the
 *  exact sections of the egg and of the lobed object with their true normals; on the
 *  ellipsoid, where every section is an ellipse (ς ≡ 0), the row against zero with an
 *  absolute tolerance and the rank 5 of the six rows. */
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "scenes.h"
#include "usvs/Ellipsoid.h"
#include "usvs/GroundTruth.h"
#include "usvs/InteractionMatrix.h"
#include "usvs/ObjectShape.h"
#include "usvs/Pose.h"

namespace usvs {
namespace {

using SixRows = Eigen::Matrix<double, 6, 6>;
using SixFeatures = Eigen::Matrix<double, 6, 1>;

/** Characteristic length [m] that makes the rotation columns comparable with the
 *  translation columns in the relative errors (object size). */
constexpr double kLength = 0.02;
/** Rays of the exact sections: for the features (polar quadrature, spectrally accurate) and
 *  for the contour behind L (its trapezoidal tangents are accurate to ~(2π k/N)²/6, an
 *  error that the skew row, a small difference of order-3 moments, amplifies). */
constexpr int kFeatureRays = 1024, kContourRays = 16384;
/** The snake's contour samples (contour.samples of the shipped configs). */
constexpr int kSnakeSamples = 64;
constexpr double kMarchStep = 2.5e-4, kMaxRadius = 0.05;

/** The section of \p object by the image plane of \p wMp, exact to rounding: rays from the
 *  in-plane point c nearest to the object's centre, each crossing of F = 0 bracketed by
 *  marching and bisected to machine precision. */
struct ExactSection {
  Moments moments;                       ///< polar quadrature of ρ(θ) about c, translated
  std::vector<Eigen::Vector2d> contour;  ///< c + ρ(θ_k)(cos θ_k, sin θ_k)
};

/** nullopt when c lies outside or a ray leaves and re-enters the object (not star-shaped
 *  about c: then no polar quadrature). */
std::optional<ExactSection> exactSection(const ObjectShape& object, const vpHomogeneousMatrix& wMp, int rays,
                                         bool check_star = false) {
  const Eigen::Matrix3d wRp = toEigen(wMp.getRotationMatrix());
  const Eigen::Vector3d wtp = toEigen(wMp.getTranslationVector());
  const Eigen::Vector2d c = (wRp.transpose() * (object.bounds().center() - wtp)).head<2>();
  auto F = [&](const Eigen::Vector2d& p) { return object.F(wtp + wRp.leftCols<2>() * p); };
  if (!(F(c) < 0)) return std::nullopt;
  ExactSection s;
  Moments about;  // about c
  const double d = 2 * M_PI / rays;
  for (int k = 0; k < rays; ++k) {
    const Eigen::Vector2d e(std::cos(k * d), std::sin(k * d));
    double inside = 0, outside = kMarchStep;
    while (F(c + outside * e) < 0) {
      inside = outside;
      outside += kMarchStep;
      if (outside > kMaxRadius) return std::nullopt;
    }
    if (check_star)
      for (double r = outside; r < kMaxRadius; r += 4 * kMarchStep)
        if (F(c + r * e) < 0) return std::nullopt;
    for (int i = 0; i < 64 && outside - inside > 0; ++i) {
      const double mid = 0.5 * (inside + outside);
      if (mid <= inside || mid >= outside) break;
      (F(c + mid * e) < 0 ? inside : outside) = mid;
    }
    const double rho = 0.5 * (inside + outside);
    s.contour.push_back(c + rho * e);
    const double r2 = rho * rho, r3 = r2 * rho, r4 = r3 * rho, r5 = r4 * rho;
    const double x = e.x(), y = e.y();
    about.m00 += d * r2 / 2;
    about.m10 += d * r3 * x / 3;
    about.m01 += d * r3 * y / 3;
    about.m20 += d * r4 * x * x / 4;
    about.m11 += d * r4 * x * y / 4;
    about.m02 += d * r4 * y * y / 4;
    about.m30 += d * r5 * x * x * x / 5;
    about.m21 += d * r5 * x * x * y / 5;
    about.m12 += d * r5 * x * y * y / 5;
    about.m03 += d * r5 * y * y * y / 5;
  }
  s.moments = about.translated(c);
  return s;
}

SixFeatures sixFeatures(const Moments& m) {
  const Features f = Features::of(m);
  return f.vector(6);
}

/** Central finite difference of the exact section's six features under probe-frame motions
 *  wMp ← wMp · exp(δ e_i). */
SixRows finiteDifferenceL(const ObjectShape& object, const vpHomogeneousMatrix& wMp, double delta = 1e-6) {
  SixRows L;
  for (int i = 0; i < 6; ++i) {
    vpColVector v(6, 0.0);
    v[i] = delta;
    const auto plus = exactSection(object, wMp * vpExponentialMap::direct(v, 1.0), kFeatureRays);
    v[i] = -delta;
    const auto minus = exactSection(object, wMp * vpExponentialMap::direct(v, 1.0), kFeatureRays);
    EXPECT_TRUE(plus && minus) << test::poseText(wMp);
    if (!plus || !minus) return SixRows::Constant(std::nan(""));
    SixFeatures ds = sixFeatures(plus->moments) - sixFeatures(minus->moments);
    ds(2) = wrapAlpha(ds(2));
    L.col(i) = ds / (2 * delta);
  }
  return L;
}

SixRows sixRows(const Interaction& i) {
  SixRows L;
  L.topRows<5>() = i.L;
  L.row(5) = i.L_skew;
  return L;
}

/** Per row, ‖(L − L_ref) D‖ / ‖L_ref D‖, D = diag(1, 1, 1, 1/ℓ, 1/ℓ, 1/ℓ). */
SixFeatures rowRelativeError(const SixRows& L, const SixRows& L_ref) {
  Eigen::Matrix<double, 6, 1> d;
  d << 1, 1, 1, 1 / kLength, 1 / kLength, 1 / kLength;
  const SixRows diff = (L - L_ref) * d.asDiagonal(), ref = L_ref * d.asDiagonal();
  return diff.rowwise().norm().cwiseQuotient(ref.rowwise().norm());
}

/** A probe pose whose image plane passes through a random point within ±3 mm of the object's
 *  centre, that point 35–45 mm deep and ±5 mm lateral in the image, the orientation \p wR0
 *  turned by a random θu of up to \p max_tilt about a random axis. */
vpHomogeneousMatrix randomPose(std::mt19937& rng, const ObjectShape& object, const Eigen::Matrix3d& wR0,
                               double max_tilt) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const Eigen::Vector3d wP =
      object.bounds().center() + 0.003 * Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
  const Eigen::Vector3d axis = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)).normalized();
  const Eigen::Vector3d tilt = axis * max_tilt * std::abs(uniform(rng));
  const Eigen::Matrix3d wRp = wR0 * toEigen(vpRotationMatrix(vpThetaUVector(tilt.x(), tilt.y(), tilt.z())));
  const Eigen::Vector2d pP(0.005 * uniform(rng), 0.040 + 0.005 * uniform(rng));
  const Eigen::AngleAxisd wRp_aa(wRp);
  Pose pose;
  pose.t_m = wP - wRp.leftCols<2>() * pP;
  pose.thetau_rad = wRp_aa.axis() * wRp_aa.angle();
  return pose.matrix();
}

struct FiniteDifferenceResult {
  int poses = 0;
  double worst_row_error = 0;  ///< the largest row relative error over the six rows
  double worst_skew_row_error = 0;
  double worst_snake_error = 0;  ///< the same with the snake's 64 contour samples: all rows, skew row
  double worst_snake_skew_error = 0;
  double min_skew = 1e9, max_skew = 0;
};

/** Compares the analytic six rows with the finite differences at \p count poses of
 *  randomPose() whose section is star-shaped about c, anisotropic enough for α to be well
 *  defined (|μ20 − μ02 + 2iμ11| ≥ 0.1 (μ20 + μ02)) and skewed enough for ς to be differentiable (ς ≥ 5e-4; the egg's
 * section through its axis has ς = 0.0037). */
FiniteDifferenceResult compareWithFiniteDifferences(const ObjectShape& object, const Eigen::Matrix3d& wR0, int count,
                                                    unsigned seed) {
  std::mt19937 rng(seed);
  const TrueSurfaceNormals normals(object);
  FiniteDifferenceResult result;
  int attempts = 0;
  while (result.poses < count && ++attempts < 20 * count) {
    const vpHomogeneousMatrix wMp = randomPose(rng, object, wR0, 25 * M_PI / 180);
    const auto section = exactSection(object, wMp, kContourRays, true);
    if (!section) continue;
    const Features f = Features::of(section->moments);
    const double mu20 = section->moments.mu20(), mu02 = section->moments.mu02(), mu11 = section->moments.mu11();
    const double anisotropy = std::hypot(mu20 - mu02, 2 * mu11) / (mu20 + mu02);
    if (f.skew < 5e-4 || anisotropy < 0.1) continue;
    const Interaction analytic = interactionMatrix(section->moments, section->contour, wMp, normals);
    if (analytic.diagnostics.grazing_points > 0) continue;
    const SixRows L_fd = finiteDifferenceL(object, wMp);
    const SixFeatures err = rowRelativeError(sixRows(analytic), L_fd);
    EXPECT_LE(err.maxCoeff(), 1e-4) << test::poseText(wMp) << "\nrow errors " << err.transpose() << "\nL\n"
                                    << sixRows(analytic) << "\nL_fd\n"
                                    << L_fd;
    // ς is invariant to the in-plane motions: its row has no vx, vy, ωz terms.
    EXPECT_LE(std::abs(analytic.L_skew(0)) + std::abs(analytic.L_skew(1)) + kLength * std::abs(analytic.L_skew(5)),
              1e-8 * analytic.L_skew.norm())
        << test::poseText(wMp) << "\nL_skew " << analytic.L_skew;
    // What the loop has: L from the snake's 64 samples of the same curve, exact moments.
    std::vector<Eigen::Vector2d> snake;
    for (int k = 0; k < kContourRays; k += kContourRays / kSnakeSamples) snake.push_back(section->contour[k]);
    const SixFeatures snake_err =
        rowRelativeError(sixRows(interactionMatrix(section->moments, snake, wMp, normals)), L_fd);
    // Its spectral tangents are exact for the snake's curve; here the curve is not a
    // trigonometric polynomial, and still the 64-sample skew row is within 1e-4.
    EXPECT_LE(snake_err(5), 1e-4) << test::poseText(wMp) << "\nrow errors with 64 samples " << snake_err.transpose();
    result.worst_snake_error = std::max(result.worst_snake_error, snake_err.head<5>().maxCoeff());
    result.worst_snake_skew_error = std::max(result.worst_snake_skew_error, snake_err(5));
    result.worst_row_error = std::max(result.worst_row_error, err.maxCoeff());
    result.worst_skew_row_error = std::max(result.worst_skew_row_error, err(5));
    result.min_skew = std::min(result.min_skew, f.skew);
    result.max_skew = std::max(result.max_skew, f.skew);
    ++result.poses;
  }
  return result;
}

void report(const char* name, const FiniteDifferenceResult& r) {
  std::cout << name << ": " << r.poses << " poses, skew in [" << r.min_skew << ", " << r.max_skew
            << "], worst row relative error |L - L_fd| / |L_fd| " << r.worst_row_error << " (skew row "
            << r.worst_skew_row_error << "); with the snake's " << kSnakeSamples << " samples: five rows "
            << r.worst_snake_error << ", skew row " << r.worst_snake_skew_error << '\n';
}

/** The object of \p shape with the default ObjectConfig. */
std::unique_ptr<ObjectShape> objectOf(ShapeKind shape) {
  ObjectConfig c;
  c.shape = shape;
  return makeObject(c);
}

/** The image plane near x'z' (θu = (90°, 0, 0), as the lobed scenes), across the lobes. */
Eigen::Matrix3d acrossTheLobes() { return Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).matrix(); }

TEST(SixthFeature, RowEqualsFiniteDifferenceOfExactEggSections) {
  const auto object = objectOf(ShapeKind::egg);
  // The image plane near the egg's long axis x' (probe.desired's orientation), tilted ≤ 25°.
  const FiniteDifferenceResult r = compareWithFiniteDifferences(*object, Eigen::Matrix3d::Identity(), 50, 2010u);
  report("egg", r);
  EXPECT_EQ(r.poses, 50);
}

TEST(SixthFeature, RowEqualsFiniteDifferenceOfExactLobedSections) {
  const auto object = objectOf(ShapeKind::lobed);
  const FiniteDifferenceResult r = compareWithFiniteDifferences(*object, acrossTheLobes(), 50, 2011u);
  report("lobed", r);
  EXPECT_EQ(r.poses, 50);
}

/** Two poses of each shape, other seeds: the comparison that the sanitizer build runs in place
 *  of the 50 poses above (13 times slower there: 4 minutes of CI). */
TEST(SixthFeature, RowEqualsFiniteDifferenceAtTwoPosesOfEachShape) {
  const FiniteDifferenceResult r_egg =
      compareWithFiniteDifferences(*objectOf(ShapeKind::egg), Eigen::Matrix3d::Identity(), 2, 2012u);
  const FiniteDifferenceResult r_lobed =
      compareWithFiniteDifferences(*objectOf(ShapeKind::lobed), acrossTheLobes(), 2, 2013u);
  report("egg", r_egg);
  report("lobed", r_lobed);
  EXPECT_EQ(r_egg.poses, 2);
  EXPECT_EQ(r_lobed.poses, 2);
}

TEST(SixthFeature, OnTheEllipsoidTheRowVanishesAndSixRowsHaveRankFive) {
  // Every plane section of an ellipsoid is an ellipse: ς ≡ 0, its row is zero and no sixth
  // moment feature can fix the sixth degree of freedom there.
  ObjectConfig c;
  c.shape = ShapeKind::ellipsoid;
  c.rotation_rad = {0.1, -0.2, 0.3};
  const auto object = makeObject(c);
  const Ellipsoid& ellipsoid = *object->ellipsoid();
  const EllipsoidNormalModel model(ellipsoid);
  std::mt19937 rng(2008u);
  int poses = 0;
  double worst_row = 0, worst_ratio = 0;
  while (poses < 50) {
    const vpHomogeneousMatrix wMp = randomPose(rng, *object, Eigen::Matrix3d::Identity(), 25 * M_PI / 180);
    const auto section = ellipsoid.section(wMp);
    if (!section || section->A < 1.1 * section->B) continue;
    std::vector<Eigen::Vector2d> contour;
    for (int k = 0; k < 2000; ++k) contour.push_back(section->point(2 * M_PI * k / 2000));
    const Moments m = section->moments();
    EXPECT_NEAR(skewInvariant(m), 0.0, 1e-9) << test::poseText(wMp);
    const Interaction analytic = interactionMatrix(m, contour, wMp, model);
    // Absolute: |L_ς D| against the scale 1/ℓ of a row of a dimensionless feature.
    Eigen::Matrix<double, 6, 1> d;
    d << 1, 1, 1, 1 / kLength, 1 / kLength, 1 / kLength;
    const double row = (analytic.L_skew * d.asDiagonal()).norm() * kLength;
    EXPECT_LE(row, 1e-6) << test::poseText(wMp) << "\nL_skew " << analytic.L_skew;
    worst_row = std::max(worst_row, row);
    // Rank 5: the six rows, each scaled to unit norm where it is not zero.
    SixRows L = sixRows(analytic) * d.asDiagonal();
    for (int r = 0; r < 5; ++r) L.row(r).normalize();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(L)};
    const auto& sv = svd.singularValues();
    EXPECT_GT(sv(4) / sv(0), 1e-4) << test::poseText(wMp);
    EXPECT_LE(sv(5) / sv(0), 1e-6) << test::poseText(wMp);
    worst_ratio = std::max(worst_ratio, sv(5) / sv(0));
    ++poses;
  }
  std::cout << "ellipsoid: 50 poses, worst |L_skew D|·ℓ " << worst_row << ", worst σ6/σ1 of the six rows "
            << worst_ratio << " (rank 5)\n";
}

}  // namespace
}  // namespace usvs
