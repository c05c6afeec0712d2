// usvs slice: the B-scan at a probe pose, as PNG.
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "usvs/Error.h"
#include "usvs/GroundTruth.h"
#include "usvs/PngFile.h"
#include "usvs/Simulator.h"

namespace usvs::app {

namespace {

/** Refuses, before any work, an output path that is not a .png file in an existing folder. */
void requirePngPath(const std::string& path, const std::string& option) {
  const std::filesystem::path p = std::filesystem::absolute(path);
  if (p.extension() != ".png" || !std::filesystem::is_directory(p.parent_path()))
    throw InputError(option + " " + path, "a .png file in an existing folder");
}

}  // namespace

void addSliceCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("slice", "write the B-scan that the probe sees at a pose as a PNG image");
  auto options = std::make_shared<ConfigOptions>();
  auto pose = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto clean = std::make_shared<bool>(false);
  auto truth = std::make_shared<std::string>();
  options->add(*cmd);
  cmd->add_option("--pose", *pose,
                  "probe pose in the world frame, x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg "
                  "(theta-u in degrees), or 'desired' / 'initial' for the config's probe poses; default: desired")
      ->type_name("POSE");
  cmd->add_option("--out", *out, "output PNG file")->required()->type_name("IMAGE.png");
  cmd->add_flag("--no-noise", *clean, "leave out the per-frame acquisition noise");
  cmd->add_option("--truth", *truth,
                  "also write the true section's coverage (0..255 = fraction of each pixel "
                  "inside the object; synthetic volumes only) as a PNG, for benchmarks")
      ->type_name("MASK.png");
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      const Pose wPp = poseArgument(*pose, config);
      requirePngPath(*out, "--out");
      if (!truth->empty()) requirePngPath(*truth, "--truth");
      Simulator simulator(config, &std::cerr);
      BScan image(config.image);
      if (*clean)
        simulator.slicer().slice(wPp.matrix(), image);
      else
        simulator.slicer().acquire(wPp.matrix(), image);
      if (!writePngImage(*out, image.pixels)) throw InputError("--out " + *out, "a writable .png path");
      if (!truth->empty()) {
        if (!simulator.object()) throw InputError("--truth " + *truth, "a synthetic volume (volume.source synthetic)");
        cv::Mat1b mask;
        trueSection(*simulator.object(), wPp.matrix(), config.image).coverage.pixels.convertTo(mask, CV_8U, 255.0);
        if (!writePngImage(*truth, mask)) throw InputError("--truth " + *truth, "a writable .png path");
      }
      return 0;
    };
  });
}

}  // namespace usvs::app
