// usvs volume: export the B-mode volume as MetaImage, for 3D Slicer, ITK, UsTK or PLUS.
#include <iostream>
#include <memory>

#include "commands.h"
#include "usvs/Simulator.h"
#include "usvs/VolumeIO.h"

namespace usvs::app {

void addVolumeCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("volume", "build (or load) the config's B-mode volume and write it as .mhd/.raw");
  auto options = std::make_shared<ConfigOptions>();
  auto out = std::make_shared<std::string>();
  options->add(*cmd);
  cmd->add_option("--out", *out, "output MetaImage header; the .raw goes beside it")->required()->type_name("FILE.mhd");
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      const Simulator simulator(config, &std::cerr);
      writeMetaImage(*out, simulator.volume());
      return 0;
    };
  });
}

}  // namespace usvs::app
