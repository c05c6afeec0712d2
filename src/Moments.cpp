#include "usvs/Moments.h"

#include <cmath>

namespace usvs {

double signedArea(const std::vector<Eigen::Vector2d>& xy) {
  double twice = 0.0;
  for (std::size_t k = 0; k < xy.size(); ++k) {
    const Eigen::Vector2d& p = xy[k];
    const Eigen::Vector2d& q = xy[(k + 1) % xy.size()];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * twice;
}

double binomial(int n, int k) {
  static const double table[4][4] = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};
  return table[n][k];
}

namespace {

/** ∬ (x + tx)^p (y + ty)^q over the region of moments \p m: Σ C(p,k) C(q,l) tx^(p−k) ty^(q−l) m_kl,
 *  summed from m_pq down (for order ≤ 2 the same sums, in the same order, as before order 3). */
double shiftedMoment(const Moments& m, int p, int q, double tx, double ty) {
  double sum = m.raw(p, q);
  for (int l = q; l >= 0; --l)
    for (int k = p; k >= 0; --k)
      if (k != p || l != q)
        sum += binomial(p, k) * binomial(q, l) * std::pow(tx, p - k) * std::pow(ty, q - l) * m.raw(k, l);
  return sum;
}

}  // namespace

double Moments::raw(int i, int j) const {
  if (i < 0 || j < 0 || i + j > 3) return 0.0;
  const double table[4][4] = {{m00, m01, m02, m03}, {m10, m11, m12, 0}, {m20, m21, 0, 0}, {m30, 0, 0, 0}};
  return table[i][j];
}

double Moments::mu(int p, int q) const { return shiftedMoment(*this, p, q, -m10 / m00, -m01 / m00); }

Moments Moments::translated(const Eigen::Vector2d& t) const {
  Moments m;
  double* const fields[4][4] = {{&m.m00, &m.m01, &m.m02, &m.m03},
                                {&m.m10, &m.m11, &m.m12, nullptr},
                                {&m.m20, &m.m21, nullptr, nullptr},
                                {&m.m30, nullptr, nullptr, nullptr}};
  for (int i = 0; i <= 3; ++i)
    for (int j = 0; i + j <= 3; ++j) *fields[i][j] = shiftedMoment(*this, i, j, t.x(), t.y());
  return m;
}

Moments Moments::ofPolygon(const std::vector<Eigen::Vector2d>& xy) {
  Moments m;
  const std::size_t n = xy.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double x0 = xy[k].x(), y0 = xy[k].y();
    const double x1 = xy[(k + 1) % n].x(), y1 = xy[(k + 1) % n].y();
    const double c = x0 * y1 - x1 * y0;
    m.m00 += c;
    m.m10 += (x0 + x1) * c;
    m.m01 += (y0 + y1) * c;
    m.m20 += (x0 * x0 + x0 * x1 + x1 * x1) * c;
    m.m02 += (y0 * y0 + y0 * y1 + y1 * y1) * c;
    m.m11 += (x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * c;
    m.m30 += (x0 * x0 * x0 + x0 * x0 * x1 + x0 * x1 * x1 + x1 * x1 * x1) * c;
    m.m03 += (y0 * y0 * y0 + y0 * y0 * y1 + y0 * y1 * y1 + y1 * y1 * y1) * c;
    m.m21 += (x0 * x0 * (3 * y0 + y1) + 2 * x0 * x1 * (y0 + y1) + x1 * x1 * (y0 + 3 * y1)) * c;
    m.m12 += (y0 * y0 * (3 * x0 + x1) + 2 * y0 * y1 * (x0 + x1) + y1 * y1 * (x0 + 3 * x1)) * c;
  }
  const double sign = m.m00 < 0 ? -1.0 : 1.0;
  m.m00 *= sign / 2;
  m.m10 *= sign / 6;
  m.m01 *= sign / 6;
  m.m20 *= sign / 12;
  m.m02 *= sign / 12;
  m.m11 *= sign / 24;
  m.m30 *= sign / 20;
  m.m03 *= sign / 20;
  m.m21 *= sign / 60;
  m.m12 *= sign / 60;
  return m;
}

Moments Moments::ofCoverage(const FloatImage& coverage) {
  const ImageGeometry& g = coverage.geometry;
  const double s2 = g.pixel_m * g.pixel_m;
  Moments m;
  for (int v = 0; v < coverage.pixels.rows; ++v) {
    const float* row = coverage.pixels.ptr<float>(v);
    const double y = g.y(v);
    for (int u = 0; u < coverage.pixels.cols; ++u) {
      if (row[u] <= 0.f) continue;
      const double w = row[u] * s2, x = g.x(u);
      m.m00 += w;
      m.m10 += w * x;
      m.m01 += w * y;
      m.m20 += w * (x * x + s2 / 12);
      m.m11 += w * x * y;
      m.m02 += w * (y * y + s2 / 12);
      m.m30 += w * x * (x * x + s2 / 4);
      m.m21 += w * y * (x * x + s2 / 12);
      m.m12 += w * x * (y * y + s2 / 12);
      m.m03 += w * y * (y * y + s2 / 4);
    }
  }
  return m;
}

Features Features::of(const Moments& m) {
  Features f;
  f.a = m.m00;
  f.xg = m.m10 / m.m00;
  f.yg = m.m01 / m.m00;
  const double mu20 = m.mu20(), mu11 = m.mu11(), mu02 = m.mu02();
  f.alpha = 0.5 * std::atan2(2 * mu11, mu20 - mu02);
  const double root = std::sqrt((mu20 - mu02) * (mu20 - mu02) + 4 * mu11 * mu11);
  f.l1 = std::sqrt(2 * (mu20 + mu02 + root) / m.m00);
  f.skew = skewInvariant(m);
  return f;
}

double skewInvariant(const Moments& m) {
  return std::hypot(m.mu(3, 0) + m.mu(1, 2), m.mu(2, 1) + m.mu(0, 3)) / std::pow(m.m00, 2.5);
}

Eigen::VectorXd Features::vector(int count) const {
  Eigen::VectorXd s(count);
  s.head<5>() = vector();
  if (count > 5) s(5) = skew;
  return s;
}

std::vector<const char*> Features::names(int count) {
  std::vector<const char*> n(names().begin(), names().end());
  if (count > 5) n.push_back("skew");
  return n;
}

const std::array<const char*, 5>& Features::names() {
  static const std::array<const char*, 5> n{"xg", "yg", "alpha", "area", "l1"};
  return n;
}

double wrapAlpha(double dalpha) {
  double d = std::fmod(dalpha, M_PI);
  if (d > M_PI / 2) d -= M_PI;
  if (d <= -M_PI / 2) d += M_PI;
  return d;
}

Eigen::Matrix<double, 5, 1> featureError(const Features& s, const Features& s_star) {
  Eigen::Matrix<double, 5, 1> e = s.vector() - s_star.vector();
  e(2) = wrapAlpha(e(2));
  return e;
}

Eigen::VectorXd featureError(const Features& s, const Features& s_star, int count) {
  Eigen::VectorXd e = s.vector(count) - s_star.vector(count);
  e(2) = wrapAlpha(e(2));
  return e;
}

}  // namespace usvs
