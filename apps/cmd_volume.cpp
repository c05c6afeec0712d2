// usvs volume: export the B-mode volume with its geometry (MetaImage, NRRD, NIfTI), for 3D Slicer,
// ITK, UsTK or PLUS.
#include <iostream>
#include <memory>

#include "commands.h"
#include "usvs/Simulator.h"
#include "usvs/VolumeIO.h"

namespace usvs::app {

void addVolumeCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("volume",
                                 "build (or load) the config's B-mode volume and write it with its geometry "
                                 "(.mhd + .raw, .mha, .nrrd, .nii)");
  auto options = std::make_shared<ConfigOptions>();
  auto out = std::make_shared<std::string>();
  options->add(*cmd);
  cmd->add_option("--out", *out, "output volume file: .nrrd, .mha, .mhd (its .raw goes beside it), .nii or .nii.gz")
      ->required()
      ->type_name("FILE.nrrd|.mha|.mhd");
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      requireVolumeFileName(*out, "--out");
      const Simulator simulator(config, &std::cerr);
      writeVolumeFile(*out, simulator.volume());
      return 0;
    };
  });
}

}  // namespace usvs::app
