#pragma once
/** \file StageTimer.h
 *  Wall-clock durations of the loop's stages (slice, contour, ...), summarised by median
 *  and 95th percentile, for `usvs bench` and the run summary. */
#include <array>
#include <chrono>
#include <cstddef>
#include <initializer_list>
#include <vector>

namespace usvs {

/** The stages of one loop iteration, in the order they run. truth (the simulated run's
 *  ground truth, for its logs) is left out of iteration, which is the loop's own cost. */
enum class Stage { slice, preprocess, contour, moments, interaction, control, truth, logging, iteration };

/** Number of stages. */
constexpr std::size_t kStageCount = 9;

/** The stages' names as summary.json and `usvs bench` print them (../shared/contract.md),
 *  in the enum's order. */
constexpr std::array<const char*, kStageCount> kStageNames{
    "slice", "preprocess", "contour", "moments", "interaction", "control", "truth", "logging", "iteration"};

/** Every stage, in order. */
constexpr std::array<Stage, kStageCount> kStages{Stage::slice,   Stage::preprocess,  Stage::contour,
                                                 Stage::moments, Stage::interaction, Stage::control,
                                                 Stage::truth,   Stage::logging,     Stage::iteration};

inline const char* toString(Stage stage) { return kStageNames[static_cast<std::size_t>(stage)]; }

/** Collects durations [ms] per stage. */
class StageTimer {
 public:
  using Clock = std::chrono::steady_clock;

  /** Records the time since \p start under \p stage and returns now, to chain stages. */
  Clock::time_point lap(Stage stage, Clock::time_point start);
  void add(Stage stage, double ms) { samples_[static_cast<std::size_t>(stage)].push_back(ms); }

  /** Whether \p stage has durations. */
  bool has(Stage stage) const { return !samples_[static_cast<std::size_t>(stage)].empty(); }
  /** The q-quantile (0..1, nearest rank) of a stage's durations [ms]; 0 when none. */
  double quantile(Stage stage, double q) const;
  double median(Stage stage) const { return quantile(stage, 0.5); }
  /** The q-quantile (0..1, nearest rank) of the sums, time by time, of the durations of
   *  \p stages that are timed together (preprocess and contour: one frame's segmentation)
   *  [ms]; 0 when none.
   *  \throws std::logic_error when the stages were not timed the same number of times. */
  double quantileOfSum(std::initializer_list<Stage> stages, double q) const;

 private:
  std::array<std::vector<double>, kStageCount> samples_;
};

/** The q-quantile (0..1, nearest rank) of \p samples; 0 when there are none. */
double quantile(std::vector<double> samples, double q);

/** Peak resident memory of this process [MiB] (getrusage). */
double peakRssMb();

}  // namespace usvs
