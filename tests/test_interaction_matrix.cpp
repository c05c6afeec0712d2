/** Tests of the interaction matrix L of s = (xg, yg, α, a, l1) (InteractionMatrix.h):
 *  against central finite differences of the closed-form section of an ellipsoid, the
 *  exact in-plane block of eq. (3), the sphere's area rate, a wrong model, grazing
 *  planes and the condition number. */
#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "scenes.h"
#include "usvs/Ellipsoid.h"
#include "usvs/InteractionMatrix.h"
#include "usvs/Pose.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {
namespace {

constexpr int kContourPoints = 2000;
/** Characteristic length [m] that makes L's rotation columns comparable with its
 *  translation columns in the relative errors (object size). */
constexpr double kLength = 0.02;

std::vector<Eigen::Vector2d> polygonOf(const Ellipse& e, int n = kContourPoints) {
  std::vector<Eigen::Vector2d> xy;
  for (int k = 0; k < n; ++k) xy.push_back(e.point(2 * M_PI * k / n));
  return xy;
}

/** The paper's object: centre (0, 40, 0) mm, semi-axes (20, 12, 10) mm, tilted. */
Ellipsoid paperEllipsoid() {
  const Eigen::Matrix3d wRo = toEigen(vpRotationMatrix(vpThetaUVector(0.1, -0.2, 0.3)));
  return Ellipsoid({0.0, 0.040, 0.0}, {0.020, 0.012, 0.010}, wRo);
}

/** A random probe pose whose image plane cuts \p object through a random point inside
 *  its inner 60 %, the point lying 30–45 mm deep in the image, any orientation. */
vpHomogeneousMatrix randomCuttingPose(std::mt19937& rng, const Ellipsoid& object) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::Vector3d unit;
  do unit = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
  while (unit.norm() > 1.0);
  // Q = R diag(1/a²...) Rᵀ: the inner point c + 0.6 Q^{-1/2} unit lies inside.
  const Eigen::Matrix3d sqrtQinv = Eigen::Matrix3d(object.Q()).inverse().llt().matrixL();
  const Eigen::Vector3d wP = object.center() + 0.6 * sqrtQinv * unit;
  Eigen::Vector3d axis(uniform(rng), uniform(rng), uniform(rng));
  const Eigen::Vector3d thetau = axis.normalized() * M_PI * std::abs(uniform(rng));
  const Eigen::Matrix3d wRp = toEigen(vpRotationMatrix(vpThetaUVector(thetau.x(), thetau.y(), thetau.z())));
  const Eigen::Vector2d pP(0.005 * uniform(rng), 0.0375 + 0.0075 * uniform(rng));
  const Eigen::Vector3d wtp = wP - wRp.leftCols<2>() * pP;
  Pose pose;
  pose.t_m = wtp;
  pose.thetau_rad = thetau;
  return pose.matrix();
}

/** The closed-form features of the section at wMp; asserts the plane cuts. */
Eigen::Matrix<double, 5, 1> sectionFeatures(const Ellipsoid& object, const vpHomogeneousMatrix& wMp) {
  const auto section = object.section(wMp);
  EXPECT_TRUE(section.has_value()) << test::poseText(wMp);
  return section ? Features::of(section->moments()).vector() : Eigen::Matrix<double, 5, 1>::Zero();
}

/** Central finite difference of the closed-form features under probe-frame motions
 *  wMp ← wMp · exp(δ e_i), i.e. a velocity e_i in the probe frame for δ seconds. */
FeaturesInteraction finiteDifferenceL(const Ellipsoid& object, const vpHomogeneousMatrix& wMp, double delta = 1e-6) {
  FeaturesInteraction L;
  for (int i = 0; i < 6; ++i) {
    vpColVector v(6, 0.0);
    v[i] = delta;
    const auto plus = sectionFeatures(object, wMp * vpExponentialMap::direct(v, 1.0));
    v[i] = -delta;
    const auto minus = sectionFeatures(object, wMp * vpExponentialMap::direct(v, 1.0));
    Eigen::Matrix<double, 5, 1> ds = plus - minus;
    ds(2) = wrapAlpha(ds(2));
    L.col(i) = ds / (2 * delta);
  }
  return L;
}

/** Per row, ‖(L − L_ref) D‖ / ‖L_ref D‖, D = diag(1, 1, 1, 1/ℓ, 1/ℓ, 1/ℓ): rotation
 *  columns scaled by the object size ℓ so that no column dominates by its unit. */
Eigen::Matrix<double, 5, 1> rowRelativeError(const FeaturesInteraction& L, const FeaturesInteraction& L_ref) {
  Eigen::Matrix<double, 6, 1> d;
  d << 1, 1, 1, 1 / kLength, 1 / kLength, 1 / kLength;
  const FeaturesInteraction diff = (L - L_ref) * d.asDiagonal();
  const FeaturesInteraction ref = L_ref * d.asDiagonal();
  return diff.rowwise().norm().cwiseQuotient(ref.rowwise().norm());
}

/** The largest |L_ij − L_ref,ij| / |L_ref,ij| over the entries that are at least 10⁻³ of
 *  their row's norm (columns scaled as in rowRelativeError). */
double significantEntryRelativeError(const FeaturesInteraction& L, const FeaturesInteraction& L_ref) {
  Eigen::Matrix<double, 6, 1> d;
  d << 1, 1, 1, 1 / kLength, 1 / kLength, 1 / kLength;
  const FeaturesInteraction ref = L_ref * d.asDiagonal();
  double worst = 0.0;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 6; ++c)
      if (std::abs(ref(r, c)) >= 1e-3 * ref.row(r).norm())
        worst = std::max(worst, std::abs(L(r, c) - L_ref(r, c)) / std::abs(L_ref(r, c)));
  return worst;
}

/** Random cutting poses whose section is elongated enough for α to be well defined
 *  (A/B ≥ 1.1) and not a sliver (B ≥ 2 mm). */
std::vector<vpHomogeneousMatrix> genericPoses(const Ellipsoid& object, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<vpHomogeneousMatrix> poses;
  while (static_cast<int>(poses.size()) < count) {
    const vpHomogeneousMatrix wMp = randomCuttingPose(rng, object);
    const auto section = object.section(wMp);
    if (section && section->A >= 1.1 * section->B && section->B >= 0.002) poses.push_back(wMp);
  }
  return poses;
}

TEST(InteractionMatrix, EqualsFiniteDifferenceOfExactSections) {
  const Ellipsoid object = paperEllipsoid();
  const EllipsoidNormalModel model(object);
  double worst = 0.0, worst_entry = 0.0;
  for (const vpHomogeneousMatrix& wMp : genericPoses(object, 60, 20080906u)) {
    const Interaction analytic = interactionMatrix(polygonOf(*object.section(wMp)), wMp, model);
    const FeaturesInteraction L_fd = finiteDifferenceL(object, wMp);
    const Eigen::Matrix<double, 5, 1> err = rowRelativeError(analytic.L, L_fd);
    worst = std::max(worst, err.maxCoeff());
    worst_entry = std::max(worst_entry, significantEntryRelativeError(analytic.L, L_fd));
    EXPECT_EQ(analytic.diagnostics.grazing_points, 0u) << test::poseText(wMp);
    EXPECT_LE(err.maxCoeff(), 1e-4) << test::poseText(wMp) << "\nrow errors " << err.transpose() << "\nL\n"
                                    << analytic.L << "\nL_fd\n"
                                    << L_fd;
  }
  std::cout << "worst row relative error |L - L_fd| / |L_fd| over the poses: " << worst
            << "; worst entry relative error (entries >= 1e-3 of their row): " << worst_entry << '\n';
  EXPECT_LE(worst_entry, 1e-3);
}

TEST(InteractionMatrix, InPlaneBlockIsEquation3) {
  const Ellipsoid object = paperEllipsoid();
  const EllipsoidNormalModel model(object);
  for (const vpHomogeneousMatrix& wMp : genericPoses(object, 10, 3u)) {
    const std::vector<Eigen::Vector2d> contour = polygonOf(*object.section(wMp), 400);
    const FeaturesInteraction L = interactionMatrix(contour, wMp, model).L;
    const Features s = Features::of(Moments::ofPolygon(contour));
    const double tol = 1e-12;
    SCOPED_TRACE(test::poseText(wMp));
    EXPECT_NEAR(L(0, 0), -1.0, tol);
    EXPECT_NEAR(L(0, 1), 0.0, tol);
    EXPECT_NEAR(L(0, 5), s.yg, tol);
    EXPECT_NEAR(L(1, 0), 0.0, tol);
    EXPECT_NEAR(L(1, 1), -1.0, tol);
    EXPECT_NEAR(L(1, 5), -s.xg, tol);
    EXPECT_NEAR(L(2, 0), 0.0, 1e-9);
    EXPECT_NEAR(L(2, 1), 0.0, 1e-9);
    EXPECT_NEAR(L(2, 5), -1.0, 1e-9);
    for (int row : {3, 4})
      for (int col : {0, 1, 5}) EXPECT_NEAR(L(row, col), 0.0, row == 3 ? 1e-15 : 1e-10) << row << ", " << col;
  }
}

/** A sphere of radius R, its centre at elevation pz = d in the probe frame: a = π(R² − d²)
 *  and a point of the world moves as ṗz = −vz, so ȧ = 2π d vz. */
TEST(InteractionMatrix, SphereAreaRateIsTwoPiDVz) {
  const double R = 0.010;
  for (double d : {-0.006, -0.002, 0.0015, 0.004, 0.007}) {
    const vpHomogeneousMatrix wMp(0.001, -0.003, 0.002, 0.2, -0.1, 0.4);
    const Eigen::Vector3d wC = transformPoint(wMp, {0.003, 0.040, d});
    const Ellipsoid sphere(wC, {R, R, R}, Eigen::Matrix3d::Identity());
    const auto section = sphere.section(wMp);
    ASSERT_TRUE(section.has_value());
    const FeaturesInteraction L = interactionMatrix(polygonOf(*section), wMp, EllipsoidNormalModel(sphere)).L;
    const FeaturesInteraction L_fd = finiteDifferenceL(sphere, wMp);
    // The polygon's inscribed edges shorten the contour by (2π/N)²/6 ≈ 1.6e-6.
    EXPECT_NEAR(L(3, 2), 2 * M_PI * d, 1e-5 * 2 * M_PI * R) << "d = " << d;
    EXPECT_NEAR(L_fd(3, 2), 2 * M_PI * d, 1e-6 * 2 * M_PI * R) << "d = " << d;
  }
}

/** Probe poses of the paper's kind for an object centred at \p wC: the image plane roughly
 *  across the world z axis, through a point 3–6 mm off the centre in z on either side
 *  (off the planes where the area is stationary in elevation), tilted by up to 12° about
 *  each axis, that point 30–40 mm deep in the image. */
std::vector<vpHomogeneousMatrix> paperLikePoses(const Eigen::Vector3d& wC, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<vpHomogeneousMatrix> poses;
  for (int k = 0; k < count; ++k) {
    const double elevation = (k % 2 ? 1.0 : -1.0) * (0.0045 + 0.0015 * uniform(rng));
    const Eigen::Vector3d wP = wC + Eigen::Vector3d(0.003 * uniform(rng), 0.003 * uniform(rng), elevation);
    const double tilt = 12.0 * M_PI / 180;
    Pose pose;
    pose.thetau_rad = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)) * tilt;
    const Eigen::Matrix3d wRp = toEigen(pose.matrix().getRotationMatrix());
    pose.t_m = wP - wRp.leftCols<2>() * Eigen::Vector2d(0.002 * uniform(rng), 0.035 + 0.005 * uniform(rng));
    poses.push_back(pose.matrix());
  }
  return poses;
}

TEST(InteractionMatrix, WrongModelKeepsTheSignPattern) {
  const Eigen::Matrix3d wRo = toEigen(vpRotationMatrix(vpThetaUVector(0.02, -0.03, 0.05)));
  const Ellipsoid object({0.0, 0.040, 0.0}, {0.020, 0.012, 0.010}, wRo);
  const Ellipsoid wrong(object.center() + Eigen::Vector3d(2.0, -2.0, 1.0) * 1e-3,  // 3 mm off
                        Eigen::Vector3d(0.020, 0.012, 0.010) * 1.2, wRo);          // axes 20 % off
  int compared = 0;
  for (const vpHomogeneousMatrix& wMp : paperLikePoses(object.center(), 8, 11u)) {
    const auto section = object.section(wMp);
    ASSERT_TRUE(section.has_value()) << test::poseText(wMp);
    const std::vector<Eigen::Vector2d> contour = polygonOf(*section);
    const FeaturesInteraction L_true = interactionMatrix(contour, wMp, EllipsoidNormalModel(object)).L;
    const FeaturesInteraction L_wrong = interactionMatrix(contour, wMp, EllipsoidNormalModel(wrong)).L;
    ASSERT_TRUE(L_wrong.allFinite()) << test::poseText(wMp);
    for (int r = 0; r < 5; ++r) {
      // "Clearly nonzero": at least 30 % of the row's largest entry (rotation columns scaled by ℓ).
      // Not α's out-of-plane entries: parallel sections of an ellipsoid are homothetic, so α
      // does not depend on vz at all and its ωx, ωy entries are second-order effects of the
      // surface's shape, which a model this wrong can flip (it does at one of these poses).
      Eigen::Matrix<double, 1, 6> scaled = L_true.row(r);
      scaled.tail<3>() /= kLength;
      const double big = scaled.cwiseAbs().maxCoeff();
      for (int c = 0; c < 6; ++c) {
        if (std::abs(scaled(c)) < 0.3 * big || (r == 2 && c >= 2 && c <= 4)) continue;
        ++compared;
        EXPECT_EQ(std::signbit(L_true(r, c)), std::signbit(L_wrong(r, c)))
            << test::poseText(wMp) << " entry (" << r << ", " << c << ")\nL_true\n"
            << L_true << "\nL_wrong\n"
            << L_wrong;
      }
    }
  }
  EXPECT_GE(compared, 8 * 7);
}

/** A plane that nearly touches the sphere: the section is tiny and every normal is almost
 *  the plane's normal, so nx² + ny² → 0 on the whole contour. */
TEST(InteractionMatrix, GrazingPlaneGivesFiniteLAndCountsGrazingPoints) {
  const double R = 0.010;
  const vpHomogeneousMatrix wMp(0.0, 0.0, 0.0, 0.3, 0.2, -0.1);
  const Ellipsoid sphere(transformPoint(wMp, {0.0, 0.040, R * (1 - 1e-6)}), {R, R, R}, Eigen::Matrix3d::Identity());
  const auto section = sphere.section(wMp);
  ASSERT_TRUE(section.has_value());
  const Interaction result = interactionMatrix(polygonOf(*section, 200), wMp, EllipsoidNormalModel(sphere));
  EXPECT_TRUE(result.L.allFinite()) << result.L;
  EXPECT_EQ(result.diagnostics.contour_points, 200u);
  EXPECT_EQ(result.diagnostics.grazing_points, 200u);
}

/** A model that has no normal at one contour point (zero vector), else the true one. */
class ModelWithAHole : public SurfaceNormalModel {
 public:
  ModelWithAHole(const Ellipsoid& e, std::size_t hole) : model_(e), hole_(hole) {}
  Eigen::Vector3d normal(const Eigen::Vector3d& wP, std::size_t index) const override {
    return index == hole_ ? Eigen::Vector3d::Zero() : model_.normal(wP, index);
  }

 private:
  EllipsoidNormalModel model_;
  std::size_t hole_;
};

TEST(InteractionMatrix, MissingNormalCountsAsGrazingAndKeepsLFinite) {
  const Ellipsoid object = paperEllipsoid();
  const vpHomogeneousMatrix wMp = genericPoses(object, 1, 5u).front();
  const std::vector<Eigen::Vector2d> contour = polygonOf(*object.section(wMp), 100);
  const Interaction result = interactionMatrix(contour, wMp, ModelWithAHole(object, 7));
  EXPECT_TRUE(result.L.allFinite()) << result.L;
  EXPECT_EQ(result.diagnostics.grazing_points, 1u);
}

TEST(EllipsoidNormalModel, IsTheUnitGradientAndZeroAtTheCentre) {
  const Ellipsoid object = paperEllipsoid();
  const EllipsoidNormalModel model(object);
  const Eigen::Vector3d wP = object.center() + Eigen::Vector3d(0.004, -0.003, 0.002);
  const Eigen::Vector3d n = model.normal(wP, 0);
  EXPECT_NEAR(n.norm(), 1.0, 1e-15);
  EXPECT_NEAR(n.cross(object.gradF(wP)).norm(), 0.0, 1e-12 * object.gradF(wP).norm());
  EXPECT_GT(n.dot(wP - object.center()), 0.0);  // outward
  EXPECT_EQ(model.normal(object.center(), 3), Eigen::Vector3d::Zero());
}

TEST(InteractionMatrix, EitherContourOrientationGivesTheSameL) {
  const Ellipsoid object = paperEllipsoid();
  const EllipsoidNormalModel model(object);
  const vpHomogeneousMatrix wMp = genericPoses(object, 1, 7u).front();
  std::vector<Eigen::Vector2d> contour = polygonOf(*object.section(wMp), 300);
  const FeaturesInteraction L = interactionMatrix(contour, wMp, model).L;
  std::reverse(contour.begin(), contour.end());
  EXPECT_LE((interactionMatrix(contour, wMp, model).L - L).norm(), 1e-10 * L.norm());
}

TEST(InteractionMatrix, RejectsDegenerateContours) {
  const EllipsoidNormalModel model(paperEllipsoid());
  const std::vector<Eigen::Vector2d> line{{0.0, 0.03}, {0.01, 0.03}, {0.02, 0.03}};
  EXPECT_THROW(interactionMatrix(line, vpHomogeneousMatrix(), model), std::invalid_argument);
  EXPECT_THROW(interactionMatrix({{0.0, 0.03}, {0.01, 0.03}}, vpHomogeneousMatrix(), model), std::invalid_argument);
}

TEST(ConditionNumber, IsTheRatioOfExtremeSingularValues) {
  FeaturesInteraction L = FeaturesInteraction::Zero();
  const double sv[5] = {3.0, 0.5, 2.0, 0.01, 1.0};
  for (int i = 0; i < 5; ++i) L(i, i) = sv[i];
  const Eigen::Matrix3d R = toEigen(vpRotationMatrix(vpThetaUVector(0.3, 0.4, -0.2)));
  L.leftCols<3>() = L.leftCols<3>() * R;  // an orthogonal mix of columns keeps the singular values
  EXPECT_NEAR(conditionNumber(L), 300.0, 1e-9);
  L.row(4).setZero();
  EXPECT_TRUE(std::isinf(conditionNumber(L)));
  EXPECT_TRUE(nearSingular(conditionNumber(L)));
  EXPECT_FALSE(nearSingular(10.0, 100.0));
  EXPECT_TRUE(nearSingular(100.0, 100.0));
}

/** The default desired pose of config/egg_simulation.yaml (tilted by (4, −6, 0)°) on an
 *  untilted ellipsoid of the same size, against untilted planes: through the symmetry plane
 *  z = 0, where a and l1 are stationary in elevation, and 4 mm off it, where the section
 *  keeps its aspect ratio so that the a and l1 rows are collinear (rank 4 as well). */
TEST(ConditionNumber, FlagsPlanesParallelToASymmetryPlaneButNotATiltedSection) {
  const Ellipsoid object({0.0, 0.040, 0.0}, {0.020, 0.012, 0.010}, Eigen::Matrix3d::Identity());
  const EllipsoidNormalModel model(object);
  auto cond = [&](const vpHomogeneousMatrix& wMp) {
    return conditionNumber(interactionMatrix(polygonOf(*object.section(wMp)), wMp, model).L);
  };
  const double deg = M_PI / 180;
  const double cond_desired = cond(vpHomogeneousMatrix(0.0, 0.005, 0.004, 4 * deg, -6 * deg, 0.0));
  const double cond_symmetry = cond(vpHomogeneousMatrix(0.0, 0.005, 0.0, 0.0, 0.0, 0.0));
  const double cond_parallel = cond(vpHomogeneousMatrix(0.0, 0.005, 0.004, 0.0, 0.0, 0.0));
  std::cout << "cond(L): desired pose " << cond_desired << ", symmetry plane " << cond_symmetry << ", parallel plane "
            << cond_parallel << '\n';
  EXPECT_FALSE(nearSingular(cond_desired));
  EXPECT_TRUE(nearSingular(cond_symmetry));
  EXPECT_TRUE(nearSingular(cond_parallel));
}

}  // namespace
}  // namespace usvs
