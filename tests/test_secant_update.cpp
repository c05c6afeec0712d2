#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <visp3/core/vpExponentialMap.h>

#include "usvs/PlaneSearch.h"
#include "usvs/Pose.h"
#include "usvs/SecantUpdate.h"

using namespace usvs;

namespace {

constexpr double kEll = 0.012;  ///< ℓ [m], about the egg's desired section

/** A 5 × 6 matrix of an interaction matrix's magnitudes (rows per m and per rad), seeded. */
Eigen::MatrixXd randomL(std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd L(5, 6);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 6; ++j) L(i, j) = N(rng) * (j < 3 ? 1.0 : kEll);
  return L;
}

vpHomogeneousMatrix moved(const vpHomogeneousMatrix& wMp, const Screw& xi) {
  return wMp * vpExponentialMap::direct(toColVector(xi), 1.0);
}

/** The D-norm of the screw ‖D ξ‖ [m]. */
double normD(const Screw& xi) { return std::hypot(xi.head<3>().norm(), kEll * xi.tail<3>().norm()); }

}  // namespace

TEST(SecantUpdate, AFullStepSatisfiesTheSecantEquationAndChangesNothingDOrthogonalToTheMotion) {
  std::mt19937 rng(11);
  const Eigen::MatrixXd L = randomL(rng);
  Screw xi;
  xi << 2e-4, -1e-4, 3e-4, 0.01, -0.02, 0.005;
  const vpHomogeneousMatrix wMp0(0.01, 0.02, 0.03, 0.1, -0.2, 0.3);
  Eigen::VectorXd e0(5), de(5);
  e0 << 1e-3, -2e-3, 0.1, 1e-5, 4e-4;
  de << 3e-4, 1e-4, -0.02, 2e-6, -5e-5;
  SecantUpdate secant(1.0, 1, kEll);
  secant.observe(wMp0, e0, L);
  EXPECT_EQ(secant.correction(), Eigen::MatrixXd::Zero(5, 6));  // K = 1: one frame is not a secant yet
  secant.observe(moved(wMp0, xi), e0 + de, L);
  const Eigen::MatrixXd dL = secant.correction();
  EXPECT_LT(((L + dL) * xi - de).norm(), 1e-12 * de.norm()) << "dL =\n" << dL;
  // (B1) is rank one along D² ξ: a motion D-orthogonal to ξ sees no correction.
  Screw D2xi = xi;
  D2xi.tail<3>() *= kEll * kEll;
  Screw other;
  other << 1, 2, 3, 4, 5, 6;
  other -= other.dot(D2xi) / xi.dot(D2xi) * xi;
  EXPECT_LT((dL * other).norm(), 1e-12 * dL.norm() * other.norm());
}

TEST(SecantUpdate, WrapsAlphaAndSkipsAWindowWithoutMotion) {
  std::mt19937 rng(12);
  const Eigen::MatrixXd L = randomL(rng);
  const vpHomogeneousMatrix wMp0(0.01, 0.02, 0.03, 0.1, -0.2, 0.3);
  Eigen::VectorXd e0 = Eigen::VectorXd::Zero(5), e1 = Eigen::VectorXd::Zero(5);
  e0(2) = M_PI / 2 - 0.01;  // α's error crosses the wrap: its change is 0.02 rad, not π − 0.02
  e1(2) = -M_PI / 2 + 0.01;
  Screw xi = Screw::Zero();
  xi(4) = 0.02;
  SecantUpdate secant(1.0, 1, kEll);
  secant.observe(wMp0, e0, L);
  secant.observe(moved(wMp0, xi), e1, L);
  EXPECT_NEAR(((L + secant.correction()) * xi)(2), 0.02, 1e-12);

  SecantUpdate still(1.0, 1, kEll);
  still.observe(wMp0, e0, L);
  still.observe(wMp0, e0 + Eigen::VectorXd::Ones(5), L);
  EXPECT_EQ(still.correction(), Eigen::MatrixXd::Zero(5, 6));
}

TEST(SecantUpdate, PauseKeepsTheCorrectionAndResetForgetsIt) {
  std::mt19937 rng(13);
  const Eigen::MatrixXd L = randomL(rng);
  const vpHomogeneousMatrix wMp0;
  Screw xi = Screw::Zero();
  xi(2) = 1e-3;
  SecantUpdate secant(0.5, 1, kEll);
  secant.observe(wMp0, Eigen::VectorXd::Zero(5), L);
  secant.observe(moved(wMp0, xi), Eigen::VectorXd::Constant(5, 1e-3), L);
  const Eigen::MatrixXd dL = secant.correction();
  ASSERT_GT(dL.norm(), 0);
  secant.pause();
  secant.observe(moved(wMp0, 2 * xi), Eigen::VectorXd::Constant(5, 5.0), L);  // a new window's first frame
  EXPECT_EQ(secant.correction(), dL);
  secant.reset();
  EXPECT_EQ(secant.correction(), Eigen::MatrixXd::Zero(5, 6));
  EXPECT_THROW(SecantUpdate(1.5, 10, kEll), std::invalid_argument);
  EXPECT_THROW(SecantUpdate(0.3, 0, kEll), std::invalid_argument);
  EXPECT_THROW(SecantUpdate(0.3, 10, 0.0), std::invalid_argument);
}

/** A sweep along the null vector of the model's L + ΔL in a world whose features change by the
 *  true L: the secants turn n towards the true free motion, so that the features no longer drift. */
TEST(SecantUpdate, TurnsTheSweepTowardsTheTrueFreeMotion) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    std::mt19937 rng(seed);
    const Eigen::MatrixXd L_true = randomL(rng);
    const Eigen::MatrixXd L_model = L_true + 0.3 * randomL(rng);  // the model's normals are off
    SecantUpdate secant(0.3, 10, kEll);
    vpHomogeneousMatrix wMp;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(5);
    Screw n_last = freeMotion(L_model, kEll);
    const double drift_before = (L_true * n_last).norm();
    const double step = 0.5e-3 * 0.04;  // the sweep's 0.5 mm/s, 25 frames a second [m a frame]
    for (int k = 0; k < 3000; ++k) {
      secant.observe(wMp, e, L_model);
      Screw n = freeMotion(L_model + secant.correction(), kEll);
      if (n.dot(n_last) < 0) n = -n;  // the sweep keeps its way (PlaneSearch.h)
      n_last = n;
      const Screw xi = step * n;
      wMp = moved(wMp, xi);
      e += L_true * xi;  // the true features' change, to first order
    }
    const double drift_after = (L_true * n_last).norm();
    EXPECT_LT(drift_after, 0.05 * drift_before)
        << "seed " << seed << ": |L n| " << drift_before << " -> " << drift_after << "\nL_true =\n"
        << L_true << "\nL_model =\n"
        << L_model;
    EXPECT_NEAR(normD(n_last), 1.0, 1e-9);
  }
}
