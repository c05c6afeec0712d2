// usvs replay: segmentation, features and cond(L) along a recorded tracked sequence, the probe
// still; writes log.csv (zero velocities), commands.csv, summary.json, config.yaml and figures/.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>

#include "commands.h"
#include "usvs/Error.h"
#include "usvs/RunLog.h"
#include "usvs/SequenceReplay.h"
#include "usvs/ServoLoop.h"
#include "usvs/StillProbe.h"

namespace fs = std::filesystem;

namespace usvs::app {
namespace {

/** Logs each iteration with the velocity the still probe received (zero, contract) and gathers
 *  the measured features' range for summary.json. */
class ReplayLog : public ServoObserver {
 public:
  /** \param count features summarised: 5, or 6 with servo.features six */
  ReplayLog(CsvRunLog& log, int count)
      : log_(log), count_(count), min_(Eigen::VectorXd::Zero(count)), max_(min_), sum_(min_) {}

  void onIteration(const IterationRecord& r) override {
    IterationRecord still = r;
    still.v = Screw::Zero();
    still.saturated = false;
    log_.onIteration(still);
    if (r.frame_dropped) ++dropped_;
    if (!r.measurement || !r.measurement->ok()) return;
    const Eigen::VectorXd s = r.measurement->s.vector(count_);
    if (measured_ == 0) min_ = max_ = s;
    min_ = min_.cwiseMin(s);
    max_ = max_.cwiseMax(s);
    sum_ += s;
    ++measured_;
  }

  /** {frames measured, dropped, and per feature min, max, mean}. */
  nlohmann::json summary() const {
    nlohmann::json j;
    j["frames_measured"] = measured_;
    j["frames_dropped"] = dropped_;
    j["features"] = nlohmann::json::object();
    const auto names = Features::names(count_);
    for (std::size_t i = 0; i < names.size() && measured_ > 0; ++i)
      j["features"][names[i]] = {{"min", min_(i)}, {"max", max_(i)}, {"mean", sum_(i) / measured_}};
    return j;
  }

 private:
  CsvRunLog& log_;
  int count_;
  int measured_ = 0, dropped_ = 0;
  Eigen::VectorXd min_, max_, sum_;
};

/** The config the replay runs with: the image section is the sequence's geometry, and neither
 *  convergence nor servo.max_iterations stops it (a still probe converges to nothing). */
Config replayConfig(const Config& config, const ImageGeometry& image) {
  Config c = config;
  c.image = image;
  c.servo.convergence.hold_frames = std::numeric_limits<int>::max();
  c.servo.max_iterations = std::numeric_limits<int>::max();
  return c;
}

/** Teaches \p controller from servo.desired_image, else from the replay's first frame (the seed
 *  contour.teach_seed_px); rewinds the replay. \throws InputError when no object is found. */
void teach(const Config& config, const std::string& sequence, SequenceReplay& replay, Controller& controller) {
  Frame first;
  replay.next(first);
  replay.rewind();
  std::string why;
  const BScan desired = readDesiredImage(config, config.image, "the sequence's frames");
  if (!desired.pixels.empty()) {
    if (!controller.teach(desired, first.wMp, &why))
      throw InputError(config.source_file + ": servo.desired_image", "an object to learn s* from", why);
    return;
  }
  if (!controller.teach(first.image, first.wMp, &why))
    throw InputError(sequence + ": first valid frame",
                     "an object to learn s* from (contour.teach_seed_px inside it, in " + config.source_file + ")",
                     why);
}

}  // namespace

void addReplayCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("replay",
                                 "segmentation, features and cond(L) along a recorded tracked sequence (PLUS "
                                 "sequence metafile), the probe still: log.csv as run's with zero velocities; "
                                 "exit 0 at the sequence's end, 1 when the controller stopped first, 2 on bad input");
  auto sequence = std::make_shared<std::string>();
  auto options = std::make_shared<ConfigOptions>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("sequence", *sequence, "the tracked sequence (.seq.mha / .mha, Seq_Frame####_<NAME>Transform)")
      ->required();
  options->add(*cmd);
  cmd->add_option("--out", *out, "output folder")->type_name("DIR")->required();
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      const fs::path dir(*out);
      if (fs::exists(dir) && !fs::is_directory(dir)) throw InputError("--out " + dir.string(), "a folder", "a file");
      if (config.model.kind == ModelKind::ground_truth)
        throw InputError(config.source_file + ": model.kind",
                         "ellipsoid or online for a replay (ground_truth takes the normals of a simulated object)",
                         "ground_truth");
      const VolumeConfig& vc = config.volume;
      SequenceReplay replay(readTrackedSequence(*sequence, vc.sequence_transform, {vc.window_min, vc.window_max},
                                                vc.max_memory_mb * 1048576.0),
                            *sequence, 1.0 / config.servo.rate_hz);
      const Config rc = replayConfig(config, replay.geometry());
      const auto model = makeNormalModel(rc.model, nullptr);
      StageTimer timer;
      Controller controller(rc, *model, &timer);
      teach(rc, *sequence, replay, controller);
      const Teaching& taught = controller.teaching();

      std::error_code ec;
      fs::create_directories(dir / "figures", ec);
      if (ec) throw InputError("--out " + dir.string(), "a folder that can be created", ec.message());
      std::ofstream(dir / "config.yaml") << toYaml(rc);
      RunResult result;
      nlohmann::json frames;
      {
        CsvRunLog csv((dir / "log.csv").string(), taught.measurement.s, featureCount(rc.servo.features));
        ReplayLog log(csv, featureCount(rc.servo.features));
        StillProbe still((dir / "commands.csv").string());
        result = servo(controller, replay, still, &log, nullptr, timer);
        frames = log.summary();
      }
      writeBScanFigures(dir.string(), taught, result);

      nlohmann::json summary = runSummary(rc, taught, result, timer);
      const auto pose = taught.pose.vector();
      summary["desired_pose"] = std::vector<double>(pose.begin(), pose.end());
      summary.erase("initial_pose");
      summary["sequence"] = *sequence;
      summary["frames_total"] = replay.frameCount();
      summary["frames_valid"] = replay.validFrames();
      summary["frames_skipped"] = replay.skippedFrames();
      summary.update(frames);
      std::ofstream(dir / "summary.json") << summary.dump(2) << "\n";
      std::cerr << "usvs: " << toString(result.status) << " after " << result.iterations << " frames ("
                << result.message << "); outputs in " << dir.string() << "/" << std::endl;
      return result.status == RunStatus::end_of_sequence ? 0 : 1;
    };
  });
}

}  // namespace usvs::app
