#include "usvs/SpeckleSimulator.h"

#include <algorithm>
#include <cmath>

namespace usvs {
namespace {

using cfloat = std::complex<float>;
constexpr double kFwhmToSigma = 1.0 / 2.3548200450309493;  // 2 sqrt(2 ln 2)

/** xoshiro128+: a small, fast generator for the scatterer field; one stream per slice. */
class Xoshiro128 {
 public:
  explicit Xoshiro128(std::uint64_t seed) {
    for (auto& s : s_) {
      seed += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      s = static_cast<std::uint32_t>((z ^ (z >> 31)) >> 16) | 1u;
    }
  }
  std::uint32_t next() {
    const std::uint32_t result = s_[0] + s_[3];
    const std::uint32_t t = s_[1] << 9;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = (s_[3] << 11) | (s_[3] >> 21);
    return result;
  }
  /** Uniform in (0, 1]. */
  float uniform() { return (float(next() >> 8) + 1.0f) * (1.0f / 16777216.0f); }

 private:
  std::uint32_t s_[4];
};

/** Unit-variance circular complex Gaussian samples (Box–Muller: Rayleigh modulus, uniform
 *  phase); the phase comes from a 4096-entry table. */
class ComplexGaussian {
 public:
  ComplexGaussian() : phase_(kPhases) {
    for (int i = 0; i < kPhases; ++i) phase_[i] = std::polar(1.0f, float(2.0 * M_PI * (i + 0.5) / kPhases));
  }
  cfloat operator()(Xoshiro128& rng) const {
    const float r = std::sqrt(-std::log(rng.uniform()));
    return r * phase_[rng.next() >> (32 - kPhaseBits)];
  }

 private:
  static constexpr int kPhaseBits = 12, kPhases = 1 << kPhaseBits;
  std::vector<cfloat> phase_;
};

std::vector<float> gaussianKernel(double fwhm_m, double voxel_m) {
  const double sigma = fwhm_m * kFwhmToSigma / voxel_m;
  const int half = std::max(1, int(std::ceil(3.5 * sigma)));
  std::vector<float> h(2 * half + 1);
  double energy = 0;
  for (int t = -half; t <= half; ++t) {
    const double g = std::exp(-0.5 * t * t / (sigma * sigma));
    h[t + half] = float(g);
    energy += g * g;
  }
  for (auto& x : h) x = float(x / std::sqrt(energy));
  return h;
}

/** The echogenicity amplitude gain of each voxel of one z slice (object map, depth
 *  attenuation after TGC, shadow behind the object), padded by (px, py) voxels. The
 *  volume is insonified from the plane y = 0 along +y: depth is the world y. */
class EchoMap {
 public:
  EchoMap(const ObjectShape* object, const UltrasoundConfig& us, const VolumeGeometry& g) : object_(object), g_(g) {
    background_ = float(std::pow(10.0, us.background_echogenicity_db / 20.0));
    inside_ = float(std::pow(10.0, us.object_echogenicity_db / 20.0));
    shadow_ = float(std::pow(10.0, -us.shadow_db / 20.0));
    // Round-trip loss in dB per metre of depth, less what the TGC gives back.
    residual_db_per_m_ =
        (1.0 - us.tgc_compensation) * 2.0 * us.attenuation_db_cm_mhz * (us.center_frequency_hz * 1e-6) * 100.0;
    if (object_) box_ = object_->bounds();
  }
  /** Fills gain[(j + py)·wx + (i + px)] for slice k, with wx = nx + 2 px. */
  void fill(int k, int px, int py, std::vector<float>& gain) const {
    const int nx = g_.size.x() + 2 * px, ny = g_.size.y() + 2 * py;
    gain.resize(std::size_t(nx) * ny);
    std::vector<float> shadowed(nx, 1.0f);
    if (object_ && shadow_ < 1.0f) shadowAbove(k, px, shadowed);
    for (int j = 0; j < ny; ++j) {
      const double depth = std::max(0.0, g_.origin_m.y() + (j - py) * g_.spacing_m.y());
      const float attenuation = float(std::pow(10.0, -residual_db_per_m_ * depth / 20.0));
      float* row = gain.data() + std::size_t(j) * nx;
      for (int i = 0; i < nx; ++i) {
        bool in_object = false;
        if (object_) {
          const Eigen::Vector3d P = g_.toWorld(Eigen::Vector3d(i - px, j - py, k));
          in_object = box_.contains(P) && object_->contains(P);
        }
        row[i] = attenuation * (in_object ? inside_ : background_ * shadowed[i]);
        if (in_object) shadowed[i] = shadow_;
      }
    }
  }

 private:
  /** Marks the columns whose ray from the transducer plane y = 0 down to the top of the
   *  volume crosses the object. */
  void shadowAbove(int k, int px, std::vector<float>& shadowed) const {
    const double step = g_.spacing_m.y();
    for (std::size_t i = 0; i < shadowed.size(); ++i)
      for (double y = 0.0; y < g_.origin_m.y(); y += step) {
        const Eigen::Vector3d P = g_.toWorld(Eigen::Vector3d(double(i) - px, 0, k));
        if (object_->contains({P.x(), y, P.z()})) {
          shadowed[i] = shadow_;
          break;
        }
      }
  }

  const ObjectShape* object_;
  VolumeGeometry g_;
  Eigen::AlignedBox3d box_;
  float background_, inside_, shadow_;
  double residual_db_per_m_;
};

}  // namespace

PointSpreadFunction PointSpreadFunction::sampled(const UltrasoundConfig& us, const Eigen::Vector3d& voxel_m) {
  PointSpreadFunction psf;
  psf.lateral = gaussianKernel(us.lateral_fwhm_m, voxel_m.x());
  psf.elevation = gaussianKernel(us.elevation_fwhm_m, voxel_m.z());
  // Analytic pulse: Gaussian envelope times the carrier of the round trip, e^{i 2π f0 (2y/c)}.
  const std::vector<float> envelope = gaussianKernel(axialFwhm(us), voxel_m.y());
  const int half = int(envelope.size() / 2);
  const double k = 2.0 * M_PI * us.center_frequency_hz * 2.0 / us.speed_of_sound_m_s;
  for (int t = -half; t <= half; ++t)
    psf.axial.push_back(envelope[t + half] * std::polar(1.0f, float(k * t * voxel_m.y())));
  return psf;
}

double PointSpreadFunction::axialFwhm(const UltrasoundConfig& us) {
  const double fwhm_t =
      2.3548200450309493 * 2.3548200450309493 / (2.0 * M_PI) / (us.fractional_bandwidth * us.center_frequency_hz);
  return us.speed_of_sound_m_s * fwhm_t / 2.0;
}

VolumeGeometry syntheticGeometry(const VolumeConfig& c) {
  VolumeGeometry g;
  g.spacing_m = c.voxel_m;
  g.origin_m = c.min_m;
  for (int a = 0; a < 3; ++a) g.size(a) = int(std::floor((c.max_m(a) - c.min_m(a)) / c.voxel_m(a))) + 1;
  return g;
}

std::uint8_t logCompress(double amplitude, const UltrasoundConfig& us) {
  if (!(amplitude > 0.0)) return 0;
  const double level = 20.0 * std::log10(amplitude) - (us.display_top_db - us.dynamic_range_db);
  return static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * level / us.dynamic_range_db), 0l, 255l));
}

double logExpand(double gray, const UltrasoundConfig& us) {
  return std::pow(10.0, (gray * us.dynamic_range_db / 255.0 + us.display_top_db - us.dynamic_range_db) / 20.0);
}

double expectedCnr(const UltrasoundConfig& us) {
  constexpr double kLogSpeckleStdDb = 5.57;  // std of 20 log10 of a Rayleigh envelope
  return std::abs(us.object_echogenicity_db - us.background_echogenicity_db) / (std::sqrt(2.0) * kLogSpeckleStdDb);
}

Volume simulateBMode(const ObjectShape* object, const UltrasoundConfig& us, const VolumeGeometry& geometry,
                     std::uint64_t seed, const Progress& progress) {
  const PointSpreadFunction psf = PointSpreadFunction::sampled(us, geometry.spacing_m);
  const int px = int(psf.lateral.size() / 2), py = int(psf.axial.size() / 2), pz = int(psf.elevation.size() / 2);
  const int nx = geometry.size.x(), ny = geometry.size.y(), nz = geometry.size.z();
  const int wx = nx + 2 * px, wy = ny + 2 * py;
  const std::size_t plane = std::size_t(nx) * ny;
  Volume volume(geometry);
  const EchoMap echo(object, us, geometry);
  const ComplexGaussian gaussian;

  // In-plane convolved slices k − pz .. k + pz live in a ring buffer of 2 pz + 1 planes.
  const int ring_size = 2 * pz + 1;
  std::vector<std::vector<cfloat>> ring(ring_size, std::vector<cfloat>(plane));
  std::vector<float> gain;
  std::vector<cfloat> scatterers(std::size_t(wx) * wy), axial(std::size_t(wx) * ny);
  auto inPlane = [&](int k, std::vector<cfloat>& out) {
    echo.fill(k, px, py, gain);
    Xoshiro128 rng(seed * 0x2545F4914F6CDD1Dull + std::uint64_t(k + pz + 1));
    for (std::size_t n = 0; n < scatterers.size(); ++n) scatterers[n] = gain[n] * gaussian(rng);
    std::fill(axial.begin(), axial.end(), cfloat(0));
    for (int j = 0; j < ny; ++j) {
      cfloat* dst = axial.data() + std::size_t(j) * wx;
      for (int t = 0; t <= 2 * py; ++t) {
        // Convolution: the pulse at offset t − py seen from row j comes from row j + py − (t − py).
        const cfloat h = psf.axial[2 * py - t];
        const cfloat* src = scatterers.data() + std::size_t(j + t) * wx;
        for (int i = 0; i < wx; ++i) dst[i] += h * src[i];
      }
    }
    for (int j = 0; j < ny; ++j) {
      cfloat* dst = out.data() + std::size_t(j) * nx;
      const cfloat* src = axial.data() + std::size_t(j) * wx;
      std::fill(dst, dst + nx, cfloat(0));
      for (int t = 0; t <= 2 * px; ++t) {
        const float h = psf.lateral[t];
        for (int i = 0; i < nx; ++i) dst[i] += h * src[i + t];
      }
    }
  };

  for (int k = -pz; k < pz; ++k) inPlane(k, ring[(k + pz) % ring_size]);
  std::vector<cfloat> field(plane);
  const double floor_db = us.display_top_db - us.dynamic_range_db;
  const float to_gray = float(255.0 / us.dynamic_range_db);
  for (int k = 0; k < nz; ++k) {
    inPlane(k + pz, ring[(k + 2 * pz) % ring_size]);
    std::fill(field.begin(), field.end(), cfloat(0));
    for (int t = 0; t <= 2 * pz; ++t) {
      const float h = psf.elevation[t];
      const cfloat* src = ring[(k + t) % ring_size].data();
      for (std::size_t n = 0; n < plane; ++n) field[n] += h * src[n];
    }
    std::uint8_t* dst = volume.data() + std::size_t(k) * plane;
    for (std::size_t n = 0; n < plane; ++n) {
      const float power = std::norm(field[n]);
      const float level = power > 0.f ? 10.0f * std::log10(power) - float(floor_db) : -1.0f;
      dst[n] = static_cast<std::uint8_t>(std::clamp(level * to_gray + 0.5f, 0.0f, 255.0f));
    }
    if (progress) progress(double(k + 1) / nz);
  }
  return volume;
}

}  // namespace usvs
