// Measured realism of the convolution-model B-mode volume: first- and
// second-order speckle statistics and the object's contrast, on the default parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "usvs/Config.h"
#include "usvs/SpeckleSimulator.h"

using namespace usvs;

namespace {

/** The default config's parameters on a small extent (the statistics do not depend on it). */
Config defaultsOn(const Eigen::Vector3d& min_mm, const Eigen::Vector3d& max_mm) {
  Config c = loadConfig(defaultConfigPath());
  c.volume.min_m = min_mm * 1e-3;
  c.volume.max_m = max_mm * 1e-3;
  return c;
}

struct Stats {
  double mean = 0, std = 0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  s.mean = std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  double v = 0;
  for (double xi : x) v += (xi - s.mean) * (xi - s.mean);
  s.std = std::sqrt(v / (x.size() - 1));
  return s;
}

/** −6 dB width [m] of the speckle along axis \p a: a Gaussian ρ(Δ) = exp(−Δ²/2σ²) fitted by
 *  least squares to ln ρ of the normalised intensity autocovariance at lags 1..3, FWHM = 2.355 σ.
 *  For a Gaussian PSF it equals the PSF's amplitude FWHM. */
double speckleFwhm(const Volume& v, const UltrasoundConfig& us, int a) {
  const VolumeGeometry& g = v.geometry();
  const Eigen::Vector3i n = g.size;
  std::vector<double> I(g.voxelCount());
  for (std::size_t q = 0; q < I.size(); ++q) {
    const double A = logExpand(v.data()[q], us);
    I[q] = A * A;
  }
  const Stats s = stats(I);
  double num = 0, den = 0;
  for (int lag = 1; lag <= 3; ++lag) {
    double cov = 0;
    std::size_t count = 0;
    for (int k = 0; k < n.z(); ++k)
      for (int j = 0; j < n.y(); ++j)
        for (int i = 0; i < n.x(); ++i) {
          Eigen::Vector3i p(i, j, k), q = p;
          q(a) += lag;
          if (q(a) >= n(a)) continue;
          cov += (I[v.index(i, j, k)] - s.mean) * (I[v.index(q.x(), q.y(), q.z())] - s.mean);
          ++count;
        }
    const double rho = cov / count / (s.std * s.std);
    if (rho < 0.05) break;
    // ln ρ = −Δ²/(2σ²): least squares on 1/(2σ²).
    num += -std::log(rho) * lag * lag;
    den += double(lag) * lag * lag * lag;
  }
  const double sigma_voxels = std::sqrt(1.0 / (2.0 * num / den));
  return 2.3548200450309493 * sigma_voxels * g.spacing_m(a);
}

}  // namespace

class HomogeneousTissue : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    config_ = new Config(defaultsOn({-6, 4, -6}, {6, 16, 6}));  // far above the object
    volume_ = new Volume(simulateBMode(nullptr, config_->ultrasound, syntheticGeometry(config_->volume), 7));
  }
  static void TearDownTestSuite() {
    delete volume_;
    delete config_;
  }
  static Config* config_;
  static Volume* volume_;
};
Config* HomogeneousTissue::config_ = nullptr;
Volume* HomogeneousTissue::volume_ = nullptr;

TEST_F(HomogeneousTissue, EnvelopeIsRayleighMeanOverStd191) {
  std::vector<double> A(volume_->geometry().voxelCount());
  for (std::size_t q = 0; q < A.size(); ++q) A[q] = logExpand(volume_->data()[q], config_->ultrasound);
  const Stats s = stats(A);
  std::cout << "envelope mean/std " << s.mean / s.std << "\n";
  EXPECT_NEAR(s.mean / s.std, 1.91, 0.05) << "mean " << s.mean << " std " << s.std;
}

TEST_F(HomogeneousTissue, LogDomainStdIs557dB) {
  std::vector<double> dB(volume_->geometry().voxelCount());
  for (std::size_t q = 0; q < dB.size(); ++q) dB[q] = volume_->data()[q] * config_->ultrasound.dynamic_range_db / 255.0;
  std::cout << "log-domain std " << stats(dB).std << " dB\n";
  EXPECT_NEAR(stats(dB).std, 5.57, 0.3);
}

TEST_F(HomogeneousTissue, SpeckleWidthsMatchPsfWithin15Percent) {
  const UltrasoundConfig& us = config_->ultrasound;
  const double expected[3] = {us.lateral_fwhm_m, PointSpreadFunction::axialFwhm(us), us.elevation_fwhm_m};
  const char* axis[3] = {"lateral (x)", "axial (y)", "elevation (z)"};
  for (int a = 0; a < 3; ++a) {
    const double w = speckleFwhm(*volume_, us, a);
    std::cout << axis[a] << " speckle -6 dB width " << w * 1e3 << " mm, PSF " << expected[a] * 1e3 << " mm\n";
    EXPECT_NEAR(w / expected[a], 1.0, 0.15)
        << axis[a] << ": speckle " << w * 1e3 << " mm, PSF " << expected[a] * 1e3 << " mm";
  }
}

TEST(SpeckleSimulator, AxialFwhmOfDefaultPulse) {
  UltrasoundConfig us;  // 7.5 MHz, 60 % bandwidth, 1540 m/s
  EXPECT_NEAR(PointSpreadFunction::axialFwhm(us), 0.151e-3, 0.002e-3);
}

TEST(SpeckleSimulator, ObjectContrastToNoiseRatioAsConfigured) {
  // The egg of the default config: −12 dB hypoechoic in 0 dB tissue. In fully developed
  // speckle each region's log-domain std is 5.57 dB, so CNR = 12 / sqrt(2 · 5.57²) = 1.52.
  const Config c = defaultsOn({-6, 26, -3}, {6, 54, 3});
  const auto egg = makeObject(c.object);
  const Volume v = simulateBMode(egg.get(), c.ultrasound, syntheticGeometry(c.volume), 3);
  const VolumeGeometry& g = v.geometry();
  std::vector<double> in, out;
  const double margin = 1.5e-3;  // stay a PSF width away from the boundary
  for (int k = 0; k < g.size.z(); ++k)
    for (int j = 0; j < g.size.y(); ++j)
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d P = g.toWorld(Eigen::Vector3d(i, j, k));
        const double dB = v.at(i, j, k) * c.ultrasound.dynamic_range_db / 255.0;
        const bool inside_deep =
            egg->contains(P + Eigen::Vector3d(0, margin, 0)) && egg->contains(P - Eigen::Vector3d(0, margin, 0)) &&
            egg->contains(P + Eigen::Vector3d(margin, 0, 0)) && egg->contains(P - Eigen::Vector3d(margin, 0, 0));
        const bool outside_far = !egg->contains(P + Eigen::Vector3d(0, margin, 0)) &&
                                 !egg->contains(P - Eigen::Vector3d(0, margin, 0)) && !egg->contains(P);
        if (inside_deep)
          in.push_back(dB);
        else if (outside_far)
          out.push_back(dB);
      }
  ASSERT_GT(in.size(), 10000u);
  ASSERT_GT(out.size(), 10000u);
  const Stats si = stats(in), so = stats(out);
  const double cnr = std::abs(so.mean - si.mean) / std::hypot(si.std, so.std);
  const double expected = expectedCnr(c.ultrasound);
  std::cout << "CNR " << cnr << ", configured " << expected << "\n";
  EXPECT_NEAR(expected, 1.52, 0.01);
  EXPECT_NEAR(cnr / expected, 1.0, 0.1) << "inside " << si.mean << "±" << si.std << " dB, outside " << so.mean << "±"
                                        << so.std << " dB";
}

TEST(SpeckleSimulator, DeterministicForASeedAndDifferentAcrossSeeds) {
  const Config c = defaultsOn({-2, 10, -2}, {2, 12, 2});
  const VolumeGeometry g = syntheticGeometry(c.volume);
  const Volume a = simulateBMode(nullptr, c.ultrasound, g, 5), b = simulateBMode(nullptr, c.ultrasound, g, 5),
               d = simulateBMode(nullptr, c.ultrasound, g, 6);
  EXPECT_TRUE(std::equal(a.data(), a.data() + g.voxelCount(), b.data()));
  EXPECT_FALSE(std::equal(a.data(), a.data() + g.voxelCount(), d.data()));
}

TEST(SpeckleSimulator, ShadowDarkensTissueBehindTheObject) {
  // Tissue below the egg (y 56–60 mm; the egg spans y 28–52 mm at x = 0), with and without a
  // 20 dB shadow; the same seed, so only the shadow differs.
  Config c = defaultsOn({-4, 54, -2}, {4, 62, 2});
  const auto egg = makeObject(c.object);
  const VolumeGeometry g = syntheticGeometry(c.volume);
  const Volume plain = simulateBMode(egg.get(), c.ultrasound, g, 3);
  c.ultrasound.shadow_db = 20;
  const Volume shadowed = simulateBMode(egg.get(), c.ultrasound, g, 3);
  auto meanGray = [&](const Volume& v) {
    double sum = 0;
    for (std::size_t q = 0; q < g.voxelCount(); ++q) sum += v.data()[q];
    return sum / g.voxelCount();
  };
  const double gray_per_db = 255.0 / c.ultrasound.dynamic_range_db;
  EXPECT_GT(meanGray(plain) - meanGray(shadowed), 15 * gray_per_db);
}
