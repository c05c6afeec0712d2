// usvs: ultrasound visual servoing on B-mode image moments. See README.md.
#include <iostream>

#include "commands.h"
#include "usvs/Error.h"

namespace usvs::app {

void ConfigOptions::add(CLI::App& cmd, bool as_option) {
  const std::string help =
      "YAML config (default: config/egg_simulation.yaml of the data folder: $USVS_DATA_DIR, "
      "else <prefix>/share/usvs of an installed usvs, else the source tree)";
  if (as_option)
    cmd.add_option("--config", path, help);
  else
    cmd.add_option("config", path, help);
  cmd.add_option("--set", overrides, "override a config key by its dotted path, value in YAML: --set servo.gain=0.1")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

Pose poseArgument(const std::string& text, const Config& config) {
  if (text.empty() || text == "desired") return config.probe.desired;
  if (text == "initial") return config.probe.initial;
  return parsePose(text, "--pose");
}

}  // namespace usvs::app

int main(int argc, char** argv) {
  using namespace usvs::app;
  CLI::App app{
      "usvs: guides a 2D ultrasound probe by visual servoing on B-mode image moments "
      "(Mebarki, Krupa, Collewet, MICCAI 2008)"};
  app.set_version_flag("--version", std::string("usvs ") + USVS_VERSION);
  app.require_subcommand(1);
  Action action;
  addRunCommand(app, action);
  addSliceCommand(app, action);
  addSegmentCommand(app, action);
  addFeaturesCommand(app, action);
  addBenchCommand(app, action);
  addVolumeCommand(app, action);
  addReconstructCommand(app, action);
  addServeCommand(app, action);
  addReplayCommand(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    return action();
  } catch (const usvs::InputError& e) {
    std::cerr << "usvs: " << e.what() << std::endl;
    return 2;
  }
}
