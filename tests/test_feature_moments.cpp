/** Tests of FeatureMoments (FeatureMoments.h) inside ViSP's vpServo: the control law is
 *  −λ L⁺ (s − s*) with α wrapped, −λ L⁻¹ (s − s*) with six features, the select mask
 *  restricts rows, and a servo loop on
 *  exact ellipsoid sections converges in the image. */
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>
#include <visp3/visual_features/vpFeatureException.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>
#include <Eigen/LU>
#include <Eigen/QR>

#include "usvs/Ellipsoid.h"
#include "usvs/FeatureMoments.h"
#include "usvs/InteractionMatrix.h"
#include "usvs/Pose.h"
#include "usvs/SurfaceNormalModel.h"

namespace usvs {
namespace {

std::vector<Eigen::Vector2d> polygonOf(const Ellipse& e, int n = 2000) {
  std::vector<Eigen::Vector2d> xy;
  for (int k = 0; k < n; ++k) xy.push_back(e.point(2 * M_PI * k / n));
  return xy;
}

Ellipsoid paperEllipsoid() {
  const Eigen::Matrix3d wRo = toEigen(vpRotationMatrix(vpThetaUVector(0.05, -0.04, 0.1)));
  return Ellipsoid({0.0, 0.040, 0.0}, {0.020, 0.012, 0.010}, wRo);
}

/** Features and L of the exact section at wMp, with the exact model. */
void measure(const Ellipsoid& object, const vpHomogeneousMatrix& wMp, FeatureMoments& feature) {
  const auto section = object.section(wMp);
  ASSERT_TRUE(section.has_value()) << Pose::fromMatrix(wMp).t_m.transpose();
  const std::vector<Eigen::Vector2d> contour = polygonOf(*section);
  feature.build(Features::of(Moments::ofPolygon(contour)),
                interactionMatrix(contour, wMp, EllipsoidNormalModel(object)).L);
}

Eigen::VectorXd toEigen(const vpColVector& v) {
  Eigen::VectorXd e(v.size());
  for (unsigned int i = 0; i < v.size(); ++i) e(i) = v[i];
  return e;
}

const double kDeg = M_PI / 180;

TEST(FeatureMoments, ServoControlLawIsMinusLambdaLPlusWrappedError) {
  const Ellipsoid object = paperEllipsoid();
  const vpHomogeneousMatrix wMp(0.001, 0.004, 0.003, 5 * kDeg, -4 * kDeg, 8 * kDeg);
  FeatureMoments s;
  measure(object, wMp, s);
  // A desired α almost π away: the raw difference is ±(π − 0.05), the wrapped one ∓0.05.
  const double alpha = s.features().alpha, wrapped = alpha > 0 ? -0.05 : 0.05;
  Features desired = s.features();
  desired.alpha = alpha > 0 ? alpha - M_PI + 0.05 : alpha + M_PI - 0.05;
  desired.a *= 1.1;
  desired.xg += 0.002;
  FeatureMoments s_star;
  s_star.build(desired, FeaturesInteraction::Zero());

  const double lambda = 0.3;
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(lambda);
  task.addFeature(s, s_star);
  const Eigen::VectorXd v = toEigen(task.computeControlLaw());

  const Eigen::Matrix<double, 5, 1> e = featureError(s.features(), desired);
  EXPECT_NEAR(e(2), wrapped, 1e-12);
  const FeaturesInteraction L = interactionMatrix(polygonOf(*object.section(wMp)), wMp, EllipsoidNormalModel(object)).L;
  const Eigen::Matrix<double, 6, 1> expected = -lambda * L.completeOrthogonalDecomposition().pseudoInverse() * e;
  ASSERT_EQ(v.size(), 6);
  EXPECT_LE((v - expected).norm(), 1e-9 * expected.norm())
      << "v " << v.transpose() << "\nexpected " << expected.transpose();
  EXPECT_LE((toEigen(task.getError()) - e).norm(), 1e-15);
}

TEST(FeatureMoments, SixFeaturesGiveTheInverseOfTheSquareL) {
  // Six features, a 6 × 6 L of full rank: v = −λ L⁻¹ (s − s*), whatever the row weights.
  const Ellipsoid object = paperEllipsoid();
  const vpHomogeneousMatrix wMp(0.001, 0.004, 0.003, 5 * kDeg, -4 * kDeg, 8 * kDeg);
  const auto section = object.section(wMp);
  ASSERT_TRUE(section.has_value());
  const std::vector<Eigen::Vector2d> contour = polygonOf(*section);
  Features current = Features::of(Moments::ofPolygon(contour));
  current.skew = 0.03;
  Eigen::Matrix<double, 6, 6> L;
  L.topRows<5>() = interactionMatrix(contour, wMp, EllipsoidNormalModel(object)).L;
  L.row(5) << 0.0, 0.0, 4.0, -30.0, 50.0, 0.0;  // an egg's ς row: no in-plane terms
  Features desired = current;
  desired.skew = 0.028;
  desired.xg += 0.001;
  FeatureMoments s(6), s_star(6);
  s.build(current, L);
  s_star.build(desired, Eigen::MatrixXd::Zero(6, 6));
  const RowWeights w = commensurateWeights(desired, 6);
  ASSERT_EQ(w.size(), 6);
  EXPECT_DOUBLE_EQ(w(5), desired.l1);
  s.setWeights(w);
  s_star.setWeights(w);
  EXPECT_DOUBLE_EQ(s.features().skew, 0.03);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(0.3);
  task.addFeature(s, s_star);
  const Eigen::VectorXd v = toEigen(task.computeControlLaw());
  const Eigen::VectorXd e = featureError(current, desired, 6);
  ASSERT_EQ(e.size(), 6);
  const Eigen::Matrix<double, 6, 1> expected = -0.3 * L.fullPivLu().solve(e);
  EXPECT_LE((v - expected).norm(), 1e-9 * expected.norm())
      << "v " << v.transpose() << "\nexpected " << expected.transpose();
  EXPECT_THROW(s.error(FeatureMoments()), vpFeatureException);  // a five-feature s*
}

TEST(FeatureMoments, SelectMaskRestrictsRowsOfLAndError) {
  const Ellipsoid object = paperEllipsoid();
  FeatureMoments s;
  measure(object, vpHomogeneousMatrix(0.0, 0.005, -0.004, -3 * kDeg, 6 * kDeg, 2 * kDeg), s);
  Features desired = s.features();
  desired.alpha -= 3.0;  // wraps to π − 3
  desired.a *= 0.9;
  FeatureMoments s_star;
  s_star.build(desired, FeaturesInteraction::Zero());
  const unsigned int select = FeatureMoments::selectAlpha() | FeatureMoments::selectArea();
  const vpMatrix L = s.interaction(select);
  const vpColVector e = s.error(s_star, select);
  const vpMatrix L_all = s.interaction();
  ASSERT_EQ(L.getRows(), 2u);
  ASSERT_EQ(L.getCols(), 6u);
  ASSERT_EQ(e.size(), 2u);
  for (unsigned int c = 0; c < 6; ++c) {
    EXPECT_EQ(L[0][c], L_all[2][c]);
    EXPECT_EQ(L[1][c], L_all[3][c]);
  }
  EXPECT_NEAR(e[0], 3.0 - M_PI, 1e-12);
  EXPECT_NEAR(e[1], 0.1 * s.features().a, 1e-15);
}

TEST(FeatureMoments, RefusesUseBeforeBuildAndForeignDesiredFeatures) {
  FeatureMoments s;
  EXPECT_THROW(s.interaction(), vpFeatureException);
  s.build(Features{0.0, 0.04, 0.1, 3e-4, 0.015}, FeaturesInteraction::Ones());
  vpFeaturePoint point;
  EXPECT_THROW(s.error(point), vpFeatureException);
}

TEST(FeatureMoments, DuplicateCopiesFeaturesAndInteraction) {
  FeatureMoments s;
  const Features f{0.001, 0.04, 0.2, 3e-4, 0.015};
  FeaturesInteraction L = FeaturesInteraction::Zero();
  L(2, 5) = -1.0;
  L(3, 2) = 0.05;
  s.build(f, L);
  const std::unique_ptr<vpBasicFeature> copy(s.duplicate());
  EXPECT_EQ(copy->getDimension(), 5u);
  const vpMatrix Lc = copy->interaction();
  EXPECT_EQ(Lc[2][5], -1.0);
  EXPECT_EQ(Lc[3][2], 0.05);
  for (unsigned int i = 0; i < 5; ++i) EXPECT_EQ((*copy)[i], f.vector()(i));
}

/** v = −λ (W L)⁺ W e through vpServo, for row weights w on s and s*. */
Eigen::Matrix<double, 6, 1> weightedLaw(const Features& s, const FeaturesInteraction& L, const Features& desired,
                                        const RowWeights& w, double lambda) {
  FeatureMoments current, goal;
  current.build(s, L);
  goal.build(desired, FeaturesInteraction::Zero());
  current.setWeights(w);
  goal.setWeights(w);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(lambda);
  task.addFeature(current, goal);
  return toEigen(task.computeControlLaw());
}

TEST(FeatureMoments, CommensurateWeightsLeaveAWellConditionedLawUnchanged) {
  const Ellipsoid object = paperEllipsoid();
  const vpHomogeneousMatrix wMp(0.001, 0.004, 0.003, 5 * kDeg, -4 * kDeg, 8 * kDeg);
  FeatureMoments s;
  measure(object, wMp, s);
  const FeaturesInteraction L = interactionMatrix(polygonOf(*object.section(wMp)), wMp, EllipsoidNormalModel(object)).L;
  Features desired = s.features();
  desired.a *= 1.05;
  desired.alpha += 0.1;
  desired.yg -= 0.001;
  const RowWeights w = commensurateWeights(desired);
  EXPECT_NEAR(w(2), desired.l1, 1e-15);
  EXPECT_NEAR(w(3) * 2 * std::sqrt(desired.a), 1.0, 1e-12);
  const Eigen::Matrix<double, 6, 1> plain =
      weightedLaw(s.features(), L, desired, RowWeights::Ones(Features::size), 0.3);
  const Eigen::Matrix<double, 6, 1> weighted = weightedLaw(s.features(), L, desired, w, 0.3);
  EXPECT_LE((weighted - plain).norm(), 1e-9 * plain.norm())
      << "weighted " << weighted.transpose() << "\nplain " << plain.transpose();
}

/** A stall of vpServo's pseudo-inverse: L of the heart config's random start 15 (seed 2026) where it
 *  stopped with the area 8.8 % above a*. α is ill-defined on that nearly isotropic
 *  section (∂α/∂vz = 204 rad/m), cond(L) = 1.43e6 in SI: vpServo's pseudo-inverse
 *  zeroes the last singular value (< 1e-6·σ_max), the area's direction, and sends v ≈ 0.
 *  With the rows in metres the law drives the area error at the rate −λ. */
TEST(FeatureMoments, CommensurateWeightsKeepTheAreaDirectionOfAnIllDefinedAlpha) {
  FeaturesInteraction L;
  L << -1.0, 0.0, -8.067668e-02, -3.264011e-03, 1.132514e-02, 2.436392e-02,  //
      0.0, -1.0, -2.873525e-01, -1.910621e-02, 1.752702e-03, -1.580957e-03,  //
      0.0, 0.0, 2.037678e+02, 7.617142e+00, -3.554207e+00, -1.0,             //
      0.0, 0.0, -7.301216e-02, -1.867398e-03, 1.402864e-04, 0.0,             //
      0.0, 0.0, -8.732169e-01, -2.194239e-02, 3.732667e-03, 0.0;
  const Features desired{1.5813e-03, 2.4366e-02, -1.5065, 2.8335e-04, 1.0987e-02};
  Features s = desired;
  s.a *= 1.088;
  const double lambda = 0.07;
  const Eigen::Matrix<double, 5, 1> e = featureError(s, desired);
  ASSERT_GT(conditionNumber(L), 1e6);
  const Eigen::Matrix<double, 6, 1> plain = weightedLaw(s, L, desired, RowWeights::Ones(Features::size), lambda);
  const Eigen::Matrix<double, 6, 1> weighted = weightedLaw(s, L, desired, commensurateWeights(desired), lambda);
  // ṡ = L v: the plain law leaves the area error nearly untouched, the weighted one is −λ e.
  EXPECT_LT(std::abs((L * plain)(3)), 0.05 * lambda * e(3)) << "plain v " << plain.transpose();
  EXPECT_LE((L * weighted + lambda * e).norm(), 1e-6 * lambda * e.norm()) << "weighted v " << weighted.transpose();
}

/** The loop of the paper on exact sections and the exact model: vpServo with these
 *  features brings s to s* taught at another pose (teach by showing). */
TEST(FeatureMoments, ServoOnExactSectionsConverges) {
  const Ellipsoid object = paperEllipsoid();
  const vpHomogeneousMatrix wMp_desired(0.0, 0.005, 0.004, 4 * kDeg, -6 * kDeg, 0.0);
  vpHomogeneousMatrix wMp(0.003, 0.003, 0.001, -6 * kDeg, 6 * kDeg, 10 * kDeg);
  FeatureMoments s, s_star;
  measure(object, wMp_desired, s_star);
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(1.0);
  task.addFeature(s, s_star);
  const double dt = 0.04;
  Eigen::Matrix<double, 5, 1> e0 = Eigen::Matrix<double, 5, 1>::Zero(), e;
  for (int k = 0; k < 250; ++k) {
    measure(object, wMp, s);
    const vpColVector v = task.computeControlLaw();
    e = featureError(s.features(), s_star.features());
    if (k == 0) e0 = e;
    wMp = wMp * vpExponentialMap::direct(v, dt);
  }
  // Each component of e decays as exp(−λ t) in first order: t = 10 s.
  for (int i = 0; i < 5; ++i) EXPECT_LE(std::abs(e(i)), 1e-3 * std::abs(e0(i)) + 1e-12) << i << ": " << e.transpose();
}

}  // namespace
}  // namespace usvs
