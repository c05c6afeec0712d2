#include "usvs/FaultInjector.h"

#include <algorithm>
#include <cmath>

namespace usvs {

FaultInjector::FaultInjector(const FaultConfig& config, double dynamic_range_db, double rate_hz)
    : config_(config), gray_per_db_(255.0 / dynamic_range_db), dt_(1.0 / rate_hz) {}

bool FaultInjector::active() const { return config_.drop_period > 0 || config_.shadow_width_m > 0; }

bool FaultInjector::dropped(int k) const {
  return config_.drop_period > 0 && k >= config_.drop_period && k % config_.drop_period < config_.drop_burst;
}

void FaultInjector::apply(int k, BScan& image) {
  if (dropped(k)) {
    if (config_.drop_kind == DropKind::frozen && !delivered_.pixels.empty())
      delivered_.pixels.copyTo(image.pixels);
    else
      image.pixels.setTo(0);
  } else if (config_.shadow_width_m > 0) {
    // A vertical band, centred at x_c = x(0) + speed·t, darkened by shadow_db.
    const ImageGeometry& g = image.geometry;
    const double x_c = g.x(0) + config_.shadow_speed_m_s * k * dt_;
    const int u0 = std::max(0, int(std::ceil(g.u(x_c - config_.shadow_width_m / 2))));
    const int u1 = std::min(g.width, int(std::floor(g.u(x_c + config_.shadow_width_m / 2))) + 1);
    const int drop = int(std::lround(config_.shadow_db * gray_per_db_));
    for (int v = 0; v < image.pixels.rows && u0 < u1; ++v) {
      std::uint8_t* row = image.pixels.ptr<std::uint8_t>(v);
      for (int u = u0; u < u1; ++u) row[u] = static_cast<std::uint8_t>(std::max(0, int(row[u]) - drop));
    }
  }
  image.pixels.copyTo(delivered_.pixels);
}

}  // namespace usvs
