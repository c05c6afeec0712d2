// usvs reconstruct: a tracked freehand sweep (PLUS sequence metafile) to a regular volume file.
#include <iostream>
#include <memory>

#include "commands.h"
#include "usvs/Error.h"
#include "usvs/TrackedSequence.h"
#include "usvs/VolumeIO.h"
#include "usvs/VolumeReconstructor.h"

namespace usvs::app {

void addReconstructCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("reconstruct",
                                 "reconstruct a regular volume from a tracked 2D sequence (PLUS sequence metafile) "
                                 "and write it with its geometry");
  auto options = std::make_shared<ConfigOptions>();
  auto sequence = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto spacing_mm = std::make_shared<double>(0.0);
  auto transform = std::make_shared<std::string>();
  auto splat = std::make_shared<std::string>("trilinear");
  cmd->add_option("sequence", *sequence, "PLUS sequence metafile (.seq.mha / .mha)")->required()->type_name("SEQUENCE");
  options->add(*cmd, true);
  cmd->add_option("--out", *out, "output volume file: .nrrd, .mha, .mhd, .nii or .nii.gz")
      ->required()
      ->type_name("VOLUME");
  cmd->add_option("--spacing-mm", *spacing_mm,
                  "voxel size (default: the config's volume.sequence_spacing_mm, else the frames' pixel size)")
      ->type_name("S")
      ->check(CLI::Range(0.005, 50.0));
  cmd->add_option("--transform", *transform,
                  "the frames' transform Seq_Frame####_<NAME>Transform (default: the config's "
                  "volume.sequence_transform, ImageToReference)")
      ->type_name("NAME");
  cmd->add_option("--splat", *splat, "how each pixel is spread over the grid (default trilinear)")
      ->check(CLI::IsMember({"nearest", "trilinear"}));
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      requireVolumeFileName(*out, "--out");
      const VolumeConfig& vc = config.volume;
      const double max_bytes = vc.max_memory_mb * 1048576.0;
      const TrackedSequence seq =
          readTrackedSequence(*sequence, transform->empty() ? vc.sequence_transform : *transform,
                              {vc.window_min, vc.window_max}, max_bytes);
      ReconstructionOptions ro;
      ro.spacing_m = *spacing_mm > 0 ? std::optional<double>(*spacing_mm * 1e-3) : vc.sequence_spacing_m;
      ro.splat = *splat == "nearest" ? SplatKind::nearest : SplatKind::trilinear;
      ro.max_bytes = max_bytes;
      ReconstructionReport report;
      const Volume volume = reconstructVolume(seq, ro, *sequence, &report);
      writeVolumeFile(*out, volume);
      std::cout << "usvs: " << reconstructionSummary(volume.geometry(), report) << "; written to " << *out << std::endl;
      return 0;
    };
  });
}

}  // namespace usvs::app
