// usvs features: the measured features, the true ones, L and cond(L) at a probe pose, as JSON.
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "usvs/ContourInitialisation.h"
#include "usvs/GroundTruth.h"
#include "usvs/SectionTracker.h"
#include "usvs/ServoLoop.h"
#include "usvs/Simulator.h"

namespace usvs::app {
namespace {

/** The first \p count (5 or 6) features, in the order of Features::names(count). */
nlohmann::json toJson(const Features& f, int count) {
  const Eigen::VectorXd s = f.vector(count);
  return std::vector<double>(s.data(), s.data() + s.size());
}

}  // namespace

void addFeaturesCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("features",
                                 "print as JSON the features s measured by segmenting the B-scan at a "
                                 "pose (from the circle of contour.teach_seed_px when given, as run's first "
                                 "frames), the true ones s_true, L (5x6, 6x6 with servo.features six) and "
                                 "cond(L); exit 1 when the segmentation fails");
  auto options = std::make_shared<ConfigOptions>();
  auto pose = std::make_shared<std::string>();
  options->add(*cmd);
  cmd->add_option("--pose", *pose,
                  "probe pose x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg (theta-u in degrees), or "
                  "'desired' / 'initial'; default: desired")
      ->type_name("POSE");
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      const vpHomogeneousMatrix wMp = poseArgument(*pose, config).matrix();
      Simulator simulator(config, &std::cerr);
      const BScan image = simulator.slicer().acquire(wMp);
      const int count = featureCount(config.servo.features);
      SectionTracker tracker(config.contour.inPixels(config.image.pixel_m), count);
      if (const std::vector<double>& seed = config.contour.teach_seed_px; !seed.empty())
        tracker.startFrom(
            teachSeedCircle(image, config.contour.inPixels(image.geometry.pixel_m), seed, config.source_file));
      const auto model = makeNormalModel(config.model, simulator.object());
      const SectionMeasurement m = tracker.measure(image, wMp, *model);
      nlohmann::json j;
      j["feature_names"] = Features::names(count);
      j["columns"] = {"vx", "vy", "vz", "wx", "wy", "wz"};
      j["segmentation"] = {{"status", toString(m.report.status)}, {"message", m.report.message}};
      if (m.ok()) {
        j["s"] = toJson(m.s, count);
        const Eigen::MatrixXd L = featureRows(m.interaction, count);
        j["L"] = nlohmann::json::array();
        for (int i = 0; i < count; ++i) {
          std::vector<double> row(6);
          for (int c = 0; c < 6; ++c) row[c] = L(i, c);
          j["L"].push_back(row);
        }
        j["cond_L"] = conditionNumber(L);
        j["grazing_points"] = m.interaction.diagnostics.grazing_points;
      } else {
        j["s"] = nullptr;
        j["L"] = nullptr;
        j["cond_L"] = nullptr;
      }
      if (const ObjectShape* object = simulator.object()) {
        const TrueSection truth = trueSection(*object, wMp, config.image);
        j["s_true"] = truth.cuts ? toJson(truth.features, count) : nlohmann::json(nullptr);
      } else {
        j["s_true"] = nullptr;
      }
      std::cout << j.dump(2) << std::endl;
      if (!m.ok())
        std::cerr << "usvs: segmentation failed (" << toString(m.report.status) << "): " << m.report.message
                  << std::endl;
      return m.ok() ? 0 : 1;
    };
  });
}

}  // namespace usvs::app
