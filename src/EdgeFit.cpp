#include "usvs/EdgeFit.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>

#include "Bilinear.h"

namespace usvs {
namespace {

/** Ridge of the normal equations, relative to their mean diagonal: keeps the step defined
 *  when some rays see no data (off the image). */
constexpr double kEdgeRidge = 1e-4;
/** Rank (eq. E_r): with fewer samples in a band, or ρ = μ_d / μ_b above kMaxMuRatio (under
 *  0.5 dB of contrast), there is nothing to fit. */
constexpr int kMinBandSamples = 50;
constexpr double kMaxMuRatio = 0.9;
/** Rank: the floor of Var[U | s] in the weights of eq. E_r. */
constexpr double kRankVarianceFloor = 0.01;

/** A frame's grey levels through a raw pointer and stride, so that the stores of a loop that
 *  reads them alias no cv::Mat header (which would be reloaded at every read). */
struct GreyLevels {
  const uchar* levels;
  std::size_t stride;
  explicit GreyLevels(const cv::Mat1b& g) : levels(g.ptr(0)), stride(g.step1()) {}
  /** The pixel on \p row and \p column, which must lie on the image. */
  const uchar* at(int row, int column) const { return levels + std::size_t(row) * stride + std::size_t(column); }
};

/** The sums of a least-squares slope of grey levels g against rows v, each about its mean
 *  (integers: exact, and short dependency chains). */
struct TrendSums {
  std::int64_t n = 0, v = 0, g = 0, vv = 0, gv = 0;
  void add(std::int64_t level, std::int64_t row) { n += 1, v += row, g += level, vv += row * row, gv += level * row; }
  double covariance() const { return n > 0 ? double(gv) - double(g) * double(v) / double(n) : 0.0; }
  double variance() const { return n > 0 ? double(vv) - double(v) * double(v) / double(n) : 0.0; }
};

/** A band sample packed as g | outside << 8 | v << 9: its grey level g, whether it lies outside
 *  the curve, the row v of its pixel. */
std::uint32_t packSample(int g, bool outside, int row) {
  return std::uint32_t(g) | std::uint32_t(outside) << 8 | std::uint32_t(row) << 9;
}
int sampleLevel(std::uint32_t p) { return int(p & 255); }
bool sampleOutside(std::uint32_t p) { return (p & 256) != 0; }
int sampleRow(std::uint32_t p) { return int(p >> 9); }

/** s of eq. E_r [grey levels per px]: the least-squares slope of the grey levels of the \p n
 *  samples \p band against their rows, common to the two bands, each about its own mean; 0 when
 *  the rows do not vary. */
double depthTrend(const std::uint32_t* band, std::size_t n) {
  TrendSums in, out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t p = band[i];
    if (sampleOutside(p))
      out.add(sampleLevel(p), sampleRow(p));
    else
      in.add(sampleLevel(p), sampleRow(p));
  }
  const double variance = in.variance() + out.variance();
  return variance > 0 ? (in.covariance() + out.covariance()) / variance : 0.0;
}

}  // namespace

void MidRankTable::setTrend(double s, double v_c, int rows) {
  shift.resize(std::size_t(rows));
  for (int v = 0; v < rows; ++v)
    shift[std::size_t(v)] = int(std::clamp(std::round(s * (v - v_c)), double(-kOffset), double(kOffset)));
}

void MidRankTable::build(const std::array<int, kLevels>& count) {
  const double n = std::accumulate(count.begin(), count.end(), 0.0);
  double below = 0;
  for (int g = 0; g < kLevels; ++g) {
    mid[g] = (below + 0.5 * count[g]) / n;
    below += count[g];
  }
}

EdgeFit::EdgeFit(const EdgeFitParameters& parameters, int harmonics, int samples)
    : parameters_(parameters), h_(harmonics) {
  const double sigma_e = parameters.sigma_px;
  const double step = parameters.step_px;
  const int reach = int(std::ceil(2 * sigma_e / step));
  t_ = Eigen::VectorXd::LinSpaced(2 * reach + 1, -reach * step, reach * step);
  Phi_ = t_.unaryExpr([&](double t) { return 0.5 * std::erfc(-t / (sigma_e * std::sqrt(2.0))); });
  dPhi_ = t_.unaryExpr(
      [&](double t) { return std::exp(-0.5 * t * t / (sigma_e * sigma_e)) / (sigma_e * std::sqrt(2 * M_PI)); });
  dense_2h_ = fourierBasis(4 * samples, 2 * h_, false);
  for (Eigen::VectorXd* v : {&data_.num, &data_.den}) v->resize(4 * samples);
}

std::size_t EdgeFit::bandSamples(const IntensityMaps& maps, const FourierCurve& curve, const Eigen::VectorXd& rho,
                                 std::vector<std::uint32_t>& band) const {
  const cv::Mat1b& g = maps.grey;
  const double W = g.cols - 1.0, H = g.rows - 1.0, gap = parameters_.band_px, step = parameters_.step_px;
  const Eigen::MatrixXd& dense = curve.dense();
  const Eigen::Vector2d& centre = curve.centre();
  const GreyLevels levels(g);
  const bool whole_image = maps.scan.empty();
  const std::size_t most = 2 * std::size_t(dense.rows()) * std::size_t(gap / step + 2);
  if (band.size() < most) band.resize(most);
  std::uint32_t* packed = band.data();
  std::size_t n = 0;
  for (int m = 0; m < int(dense.rows()); ++m) {
    const double cu = dense(m, 1), su = dense(m, h_ + 1), rho_m = rho(m);
    auto onImage = [&](double r) {
      const double u = centre.x() + r * cu, v = centre.y() + r * su;
      return r > 0 && u >= 0 && v >= 0 && u <= W && v <= H && (whole_image || inScan(maps.scan, u, v));
    };
    for (const int side : {-1, 1}) {
      // A band segment whose ends lie on the image lies on it: no test per sample (without a
      // scan region, which need not be convex).
      const bool all_on = whole_image && onImage(rho_m + side * gap) && onImage(rho_m + side * 2 * gap);
      for (double t = gap; t <= 2 * gap; t += step) {
        const double r = rho_m + side * t;
        if (!all_on && !onImage(r)) continue;
        const double u = centre.x() + r * cu, v = centre.y() + r * su;
        const int row = int(v + 0.5);
        packed[n++] = packSample(*levels.at(row, int(u + 0.5)), side > 0, row);
      }
    }
  }
  return n;
}

void EdgeFit::bandHistograms(const IntensityMaps& maps, const FourierCurve& curve, const Eigen::VectorXd& rho,
                             EdgeFitData& data, std::array<int, MidRankTable::kLevels>& inside,
                             std::array<int, MidRankTable::kLevels>& outside) const {
  const std::size_t n = bandSamples(maps, curve, rho, data.band);
  const std::uint32_t* band = data.band.data();
  data.rank.setTrend(depthTrend(band, n), curve.centre().y(), maps.grey.rows);
  inside.fill(0);
  outside.fill(0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t p = band[i];
    ++(sampleOutside(p) ? outside : inside)[data.rank.level(uchar(sampleLevel(p)), sampleRow(p))];
  }
}

bool EdgeFit::rankBands(const IntensityMaps& maps, const FourierCurve& curve, EdgeFitData& data) const {
  data.rho.noalias() = curve.dense() * curve.q();
  std::array<int, MidRankTable::kLevels> inside, outside;
  bandHistograms(maps, curve, data.rho, data, inside, outside);
  const int n_in = std::accumulate(inside.begin(), inside.end(), 0);
  const int n_out = std::accumulate(outside.begin(), outside.end(), 0);
  if (n_in < kMinBandSamples || n_out < kMinBandSamples) return false;
  // p_in, the mean mid-rank of the inside among the outside: below 1/2 when the outside is the
  // brighter band; the outside's among the inside is 1 − p_in (mid-ranks count ties half).
  data.rank.build(outside);
  double p_in = 0;
  for (int level = 0; level < MidRankTable::kLevels; ++level) p_in += inside[level] * data.rank(level);
  p_in /= n_in;
  data.bright_side = p_in < 0.5 ? 1 : -1;
  if (data.bright_side < 0) data.rank.build(inside);
  const double p = std::min(p_in, 1 - p_in);
  data.mu_ratio = p / (1 - p);
  if (data.mu_ratio >= kMaxMuRatio) return false;
  const double ratio = data.mu_ratio, side = data.bright_side;
  const Eigen::ArrayXd Phi_b = side > 0 ? Eigen::ArrayXd(Phi_) : Eigen::ArrayXd(1 - Phi_.array());
  const Eigen::ArrayXd s = ratio + (1 - ratio) * Phi_b;
  data.mu = s / (1 + s);
  data.dmu = -side * (1 - ratio) * dPhi_.array() / ((1 + s) * (1 + s));
  const Eigen::ArrayXd var = 1 - 2 / (1 + s) + 1 / (1 + 2 * s) - data.mu.array().square();
  data.weight = 1 / (var + kRankVarianceFloor);
  return true;
}

void EdgeFit::linearise(const IntensityMaps& maps, const Eigen::VectorXd& c_in, const Eigen::VectorXd& c_out,
                        const FourierCurve& curve, EdgeFitData& data) const {
  const cv::Mat1f& P = maps.linear.pixels;
  const cv::Mat1b& scan = maps.scan;
  const double W = P.cols - 1.0, H = P.rows - 1.0;
  const Eigen::MatrixXd& dense = curve.dense();
  const Eigen::Vector2d& centre = curve.centre();
  const GreyLevels levels(maps.grey);
  const int M = int(dense.rows()), K = int(t_.size()), N = curve.samples();
  for (int m = 0; m < M; ++m) {
    const int n = ((m + 2) / 4) % N;  // the contour sample nearest to the ray: its local means
    const double ci = c_in(n), d = c_out(n) - c_in(n), floor = parameters_.noise_floor * std::abs(d);
    const double cu = dense(m, 1), su = dense(m, h_ + 1), r = data.rho(m);
    const double u0 = centre.x() + r * cu, v0 = centre.y() + r * su;
    // Whether the whole ray segment lies on the image (then no test per sample).
    auto inside = [&](double t) {
      const double u = u0 + t * cu, v = v0 + t * su;
      return r + t > 0 && u >= 0 && v >= 0 && u < W && v < H && inScan(scan, u, v);
    };
    const bool all_inside = scan.empty() && inside(t_(0)) && inside(t_(K - 1));
    double num = 0, den = 0, U = 0;
    const uchar* last = nullptr;  // rank: the pixel U was read at (steps under a pixel meet it again)
    for (int k = 0; k < K; ++k) {
      if (!all_inside && !inside(t_(k))) continue;
      const double u = u0 + t_(k) * cu, v = v0 + t_(k) * su;
      if (parameters_.profile == EdgeProfile::rank) {  // eq. E_r, the profile of rankBands
        const int row = int(v + 0.5);
        const uchar* pixel = levels.at(row, int(u + 0.5));
        if (pixel != last) U = data.rank(data.rank.level(*pixel, row));
        last = pixel;
        const double w = data.weight(k), dmu = data.dmu(k);
        num += w * (U - data.mu(k)) * dmu;
        den += w * dmu * dmu;
        continue;
      }
      const double mu = ci + d * Phi_(k), dmu = -d * dPhi_(k);  // μ and ∂μ/∂δ at δ = 0
      const double sd = 1.0 / (std::abs(mu) + floor), w = sd * sd;
      num += w * (interiorBilinear(P, u, v) - mu) * dmu;
      den += w * dmu * dmu;
    }
    data.num(m) = num;
    data.den(m) = den;
  }
}

void EdgeFit::gramOfWeights(EdgeFitData& data) const {
  // Σ_m w_m φ_i φ_j (w = den) from the trigonometric sums C_j = Σ w cos jψ, S_j = Σ w sin jψ (j ≤ 2h):
  // cos kψ cos lψ = ½(cos (k−l)ψ + cos (k+l)ψ), sin kψ sin lψ = ½(cos (k−l)ψ − cos (k+l)ψ),
  // cos kψ sin lψ = ½(sin (l+k)ψ + sin (l−k)ψ).
  data.sums.noalias() = dense_2h_.transpose() * data.den;
  const Eigen::VectorXd& sums = data.sums;
  const int h2 = 2 * h_;
  auto C = [&](int j) { return sums(std::abs(j)); };
  auto S = [&](int j) { return j == 0 ? 0.0 : j > 0 ? sums(h2 + j) : -sums(h2 - j); };
  Eigen::MatrixXd& A = data.normal;
  A.resize(2 * h_ + 1, 2 * h_ + 1);
  A(0, 0) = C(0);
  for (int k = 1; k <= h_; ++k) {
    A(0, k) = A(k, 0) = C(k);
    A(0, k + h_) = A(k + h_, 0) = S(k);
    for (int l = 1; l <= h_; ++l) {
      A(k, l) = 0.5 * (C(k - l) + C(k + l));
      A(k + h_, l + h_) = 0.5 * (C(k - l) - C(k + l));
      A(k, l + h_) = A(l + h_, k) = 0.5 * (S(l + k) + S(l - k));
    }
  }
}

bool EdgeFit::gaussNewtonStep(const IntensityMaps& maps, const Eigen::VectorXd& c_in, const Eigen::VectorXd& c_out,
                              const FourierCurve& curve, EdgeFitData& data) const {
  data.rho.noalias() = curve.dense() * curve.q();
  linearise(maps, c_in, c_out, curve, data);
  gramOfWeights(data);
  const double trace = data.normal.trace();
  if (!(trace > 0)) return false;  // no contrast, or no ray on the image: nothing to fit
  data.normal.diagonal().array() += kEdgeRidge * trace / data.normal.rows();
  data.rhs.noalias() = curve.dense().transpose() * data.num;
  data.llt.compute(data.normal);
  data.dq = data.llt.solve(data.rhs);
  return data.llt.info() == Eigen::Success && data.dq.allFinite();
}

void EdgeFit::fit(const IntensityMaps& maps, const Eigen::VectorXd& c_in, const Eigen::VectorXd& c_out,
                  FourierCurve& curve) {
  if (parameters_.profile == EdgeProfile::rank) {
    if (maps.grey.size() != maps.linear.pixels.size())
      throw std::invalid_argument("EdgeFit: the rank profile reads the grey levels, IntensityMaps::grey");
    if (!rankBands(maps, curve, data_)) return;
  }
  for (int it = 0; it < parameters_.iterations; ++it) {
    if (!gaussNewtonStep(maps, c_in, c_out, curve, data_)) return;
    // At most 1 px RMS of radial motion per step.
    const double rms = FourierCurve::rmsRadial(data_.dq);
    if (rms > 1.0) data_.dq /= rms;
    curve.displace(data_.dq);
  }
}

}  // namespace usvs
