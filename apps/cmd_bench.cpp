// usvs bench: the cost of every stage of the loop, of the contour's cold starts, the volume
// build and load, peak memory.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "usvs/ContourInitialisation.h"
#include "usvs/PolarContour.h"
#include "usvs/Preprocessing.h"
#include "usvs/RunLog.h"
#include "usvs/ServoLoop.h"

namespace fs = std::filesystem;

namespace usvs::app {
namespace {

/** Logs like `usvs run` (so that the logging stage costs what it costs there) and keeps the
 *  contour's steps of every measured frame, for the contour's cost per step. */
class ContourStepLog : public ServoObserver {
 public:
  explicit ContourStepLog(CsvRunLog& log) : log_(log) {}
  void onIteration(const IterationRecord& r) override {
    log_.onIteration(r);
    if (r.measurement) steps_.push_back(r.measurement->report.iterations);
  }
  /** The q-quantile (0..1, nearest rank) of the steps per frame; 0 when none. */
  int quantile(double q) const { return int(usvs::quantile({steps_.begin(), steps_.end()}, q)); }

 private:
  CsvRunLog& log_;
  std::vector<int> steps_;
};

/** Cold starts of the contour timed per B-scan. */
constexpr int kColdStarts = 200;

/** Cold starts of the contour from \p circle on kColdStarts fresh B-scans at \p wMp, each
 *  timed as `usvs segment` times it (time_ms: the preprocessing and PolarContour::segment(),
 *  the preprocessor primed on the image size): median and p95 [ms], median steps, failures. */
nlohmann::ordered_json coldStarts(const Config& config, Simulator& simulator, const vpHomogeneousMatrix& wMp,
                                  const Circle& circle) {
  const ContourParameters parameters = config.contour.inPixels(config.image.pixel_m);
  Preprocessor preprocessor(parameters);
  PolarContour contour(parameters);
  BScan image;
  simulator.slicer().acquire(wMp, image);
  preprocessor.intensity(image);
  std::vector<double> ms, steps;
  int failures = 0;
  for (int i = 0; i < kColdStarts; ++i) {
    simulator.slicer().acquire(wMp, image);
    const auto start = std::chrono::steady_clock::now();
    const IntensityMaps& maps = preprocessor.intensity(image);
    contour.initCircle(circle.centre_px, circle.radius_px);
    const ContourReport report = contour.segment(maps);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    steps.push_back(report.iterations);
    failures += !report.ok();
  }
  return {{"circle_px", {circle.centre_px.x(), circle.centre_px.y(), circle.radius_px}},
          {"median_ms", quantile(ms, 0.5)},
          {"p95_ms", quantile(ms, 0.95)},
          {"steps_median", quantile(steps, 0.5)},
          {"count", kColdStarts},
          {"failures", failures}};
}

/** The cold starts at the taught pose (coldStarts()) from a seed, the circle a click at the
 *  taught section's centroid gives (seedCircle(); contour.teach_seed_px when the config has
 *  one), and from a far circle, 1.75 times the section's equivalent radius r = √(a/π) with
 *  its centre r/5 off the centroid (the paper's Fig. 2a). */
nlohmann::ordered_json coldStarts(const Config& config, Simulator& simulator, const Teaching& taught) {
  const ImageGeometry& g = config.image;
  const ContourParameters parameters = config.contour.inPixels(g.pixel_m);
  const Features& s = taught.measurement.s;
  const Eigen::Vector2d centroid(g.u(s.xg), g.v(s.yg));
  const double r = std::sqrt(s.a / M_PI) / g.pixel_m;
  const std::vector<double>& click = config.contour.teach_seed_px;
  std::string why;
  const std::optional<Circle> seed =
      click.empty() ? seedCircle(taught.image, parameters, centroid, &why)
                    : std::optional<Circle>(teachSeedCircle(taught.image, parameters, click, config.source_file));
  const vpHomogeneousMatrix wMp = taught.pose.matrix();
  nlohmann::ordered_json j;
  j["seed"] = seed ? coldStarts(config, simulator, wMp, *seed) : nlohmann::ordered_json{{"error", why}};
  j["far"] = coldStarts(config, simulator, wMp, Circle{centroid + Eigen::Vector2d(0.2 * r, 0), 1.75 * r});
  return j;
}

}  // namespace

void addBenchCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "bench",
      "time every stage of the loop over many iterations on the config, and the "
      "contour's cold starts; JSON on stdout, a table on stderr. Run it pinned to one core: taskset -c 0 usvs bench");
  auto options = std::make_shared<ConfigOptions>();
  auto iterations = std::make_shared<int>(1000);
  auto skip_build = std::make_shared<bool>(false);
  options->add(*cmd);
  cmd->add_option("--iterations", *iterations, "loop iterations to time (default 1000)")
      ->check(CLI::Range(1, 10000000));
  cmd->add_flag("--skip-build", *skip_build, "do not time a fresh build of the volume (volume_build_s: null)");
  cmd->callback([=, &action] {
    action = [=] {
      Config config = options->load();
      config.servo.max_iterations = *iterations;
      config.servo.convergence.hold_frames = *iterations + 1;  // time the loop, do not stop at convergence
      nlohmann::ordered_json j;
      const fs::path scratch = fs::temp_directory_path() / ("usvs_bench_" + std::to_string(getpid()));
      if (!*skip_build && config.volume.source == VolumeSource::synthetic) {
        Config fresh = config;
        fresh.volume.cache_dir = scratch.string();
        const auto object = makeObject(fresh.object);
        double build_s = 0;
        obtainVolume(fresh, object.get(), &std::cerr, &build_s);
        j["volume_build_s"] = build_s;
        config.volume.cache_dir = scratch.string();
      } else {
        j["volume_build_s"] = nullptr;
      }
      Simulator simulator(config, &std::cerr);
      j["volume_load_s"] = simulator.volumeLoadSeconds();
      ServoLoop loop(config, simulator, false);
      const Teaching& taught = loop.teach();
      const fs::path log_path = fs::temp_directory_path() / ("usvs_bench_log_" + std::to_string(getpid()) + ".csv");
      RunResult result;
      int steps_median = 0, steps_p95 = 0;
      {
        CsvRunLog log(log_path.string(), taught.measurement.s, featureCount(config.servo.features));
        ContourStepLog steps(log);
        result = loop.run(&steps);
        steps_median = steps.quantile(0.5);
        steps_p95 = steps.quantile(0.95);
      }
      fs::remove(log_path);
      fs::remove_all(scratch);
      const StageTimer& timer = loop.timer();
      for (const Stage stage : kStages)
        if (timer.has(stage))
          j["stages"][toString(stage)] = {{"median_ms", timer.median(stage)}, {"p95_ms", timer.quantile(stage, 0.95)}};
      j["tracking"] = {{"median_ms", timer.quantileOfSum({Stage::preprocess, Stage::contour}, 0.5)},
                       {"p95_ms", timer.quantileOfSum({Stage::preprocess, Stage::contour}, 0.95)}};
      j["cold_start"] = coldStarts(config, simulator, taught);
      j["reply"] = {{"median_ms", quantile(result.reply_ms, 0.5)},
                    {"p95_ms", quantile(result.reply_ms, 0.95)},
                    {"p99_ms", quantile(result.reply_ms, 0.99)}};
      j["iterations"] = result.iterations;
      j["status"] = toString(result.status);
      j["image_px"] = {config.image.width, config.image.height};
      j["contour"] = {{"harmonics", config.contour.harmonics},  {"samples", config.contour.samples},
                      {"steps_median", steps_median},           {"steps_p95", steps_p95},
                      {"band_rings", PolarContour::kBandRings}, {"interior_rings", PolarContour::kInteriorRings}};
      j["preprocess"] = {{"kernel_taps", Preprocessor(config.contour.inPixels(config.image.pixel_m)).kernelTaps()}};
      j["peak_rss_mb"] = peakRssMb();
      std::cout << j.dump(2) << std::endl;
      std::cerr << std::fixed << std::setprecision(3) << "stage          median ms    p95 ms\n";
      for (const Stage stage : kStages)
        if (timer.has(stage))
          std::cerr << std::left << std::setw(14) << toString(stage) << std::right << std::setw(10)
                    << timer.median(stage) << std::setw(10) << timer.quantile(stage, 0.95) << "\n";
      std::cerr << std::left << std::setw(14) << "tracking" << std::right << std::setw(10)
                << j["tracking"]["median_ms"].get<double>() << std::setw(10) << j["tracking"]["p95_ms"].get<double>()
                << "   (preprocess + contour of a frame)\n";
      for (const char* start : {"seed", "far"})
        if (const auto& c = j["cold_start"][start]; c.contains("median_ms"))
          std::cerr << std::left << std::setw(14) << (std::string("cold/") + start) << std::right << std::setw(10)
                    << c["median_ms"].get<double>() << std::setw(10) << c["p95_ms"].get<double>() << "   ("
                    << c["steps_median"].get<int>() << " steps, " << c["failures"].get<int>() << " of " << kColdStarts
                    << " failed)\n";
      std::cerr << "iterations " << result.iterations << " (" << toString(result.status) << "), image "
                << config.image.width << "x" << config.image.height << ", peak RSS " << peakRssMb() << " MiB\n";
      if (result.iterations < *iterations) {
        std::cerr << "usvs: the loop stopped after " << result.iterations << " iterations: " << result.message << "\n";
        return 1;
      }
      return 0;
    };
  });
}

}  // namespace usvs::app
