#include "usvs/StageTimer.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace usvs {

StageTimer::Clock::time_point StageTimer::lap(Stage stage, Clock::time_point start) {
  const auto now = Clock::now();
  add(stage, std::chrono::duration<double, std::milli>(now - start).count());
  return now;
}

double StageTimer::quantile(Stage stage, double q) const {
  return usvs::quantile(samples_[static_cast<std::size_t>(stage)], q);
}

double StageTimer::quantileOfSum(std::initializer_list<Stage> stages, double q) const {
  std::vector<double> sums;
  bool first = true;
  for (const Stage stage : stages) {
    const std::vector<double>& s = samples_[static_cast<std::size_t>(stage)];
    if (first) sums.assign(s.size(), 0.0), first = false;
    if (s.size() != sums.size())
      throw std::logic_error(std::string("StageTimer: stage ") + toString(stage) + " timed " +
                             std::to_string(s.size()) + " times, the others " + std::to_string(sums.size()));
    for (std::size_t i = 0; i < s.size(); ++i) sums[i] += s[i];
  }
  return usvs::quantile(std::move(sums), q);
}

double quantile(std::vector<double> samples, double q) {
  if (samples.empty()) return 0.0;
  const std::size_t rank = std::min(samples.size() - 1, std::size_t(std::ceil(q * samples.size())) - (q > 0 ? 1 : 0));
  std::nth_element(samples.begin(), samples.begin() + rank, samples.end());
  return samples[rank];
}

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports KiB
}

}  // namespace usvs
