#include "usvs/StageTimer.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>

namespace usvs {

StageTimer::Clock::time_point StageTimer::lap(Stage stage, Clock::time_point start) {
  const auto now = Clock::now();
  add(stage, std::chrono::duration<double, std::milli>(now - start).count());
  return now;
}

double StageTimer::quantile(Stage stage, double q) const {
  if (!has(stage)) return 0.0;
  std::vector<double> v = samples_[static_cast<std::size_t>(stage)];
  const std::size_t rank = std::min(v.size() - 1, std::size_t(std::ceil(q * v.size())) - (q > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + rank, v.end());
  return v[rank];
}

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports KiB
}

}  // namespace usvs
