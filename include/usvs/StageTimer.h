#pragma once
/** \file StageTimer.h
 *  Wall-clock durations of named pipeline stages (slice, contour, ...), summarised by
 *  median and 95th percentile, for `usvs bench` and the run summary. */
#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace usvs {

/** Collects durations [ms] per stage name. */
class StageTimer {
 public:
  using Clock = std::chrono::steady_clock;

  /** Records the time since \p start under \p stage and returns now, to chain stages. */
  Clock::time_point lap(const std::string& stage, Clock::time_point start);
  void add(const std::string& stage, double ms) { samples_[stage].push_back(ms); }

  /** The q-quantile (0..1, nearest rank) of a stage's durations [ms]; 0 when none. */
  double quantile(const std::string& stage, double q) const;
  double median(const std::string& stage) const { return quantile(stage, 0.5); }
  const std::map<std::string, std::vector<double>>& samples() const { return samples_; }

 private:
  std::map<std::string, std::vector<double>> samples_;
};

/** Peak resident memory of this process [MiB] (getrusage). */
double peakRssMb();

}  // namespace usvs
