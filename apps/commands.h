#pragma once
// The subcommands of the usvs program: each file cmd_*.cpp parses its options and wires
// library objects; the method itself lives in the library.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "usvs/Config.h"

namespace usvs::app {

/** What a subcommand runs once the command line is parsed; returns the exit status. */
using Action = std::function<int()>;

/** The config positional argument and the --set option shared by every subcommand. */
struct ConfigOptions {
  std::string path;  ///< empty: defaultConfigPath(), resolved by load() so that a bad data folder exits 2
  std::vector<std::string> overrides;

  /** Adds CONFIG.yaml (positional unless \p as_option) and --set KEY=VALUE to \p cmd. */
  void add(CLI::App& cmd, bool as_option = false);
  Config load() const { return loadConfig(path.empty() ? defaultConfigPath() : path, overrides); }
};

/** The --pose argument: empty or "desired" → probe.desired, "initial" → probe.initial,
 *  else x_mm,y_mm,z_mm,rx_deg,ry_deg,rz_deg. */
Pose poseArgument(const std::string& text, const Config& config);

void addRunCommand(CLI::App& app, Action& action);
void addFeaturesCommand(CLI::App& app, Action& action);
void addBenchCommand(CLI::App& app, Action& action);
void addSliceCommand(CLI::App& app, Action& action);
void addSegmentCommand(CLI::App& app, Action& action);
void addVolumeCommand(CLI::App& app, Action& action);
void addReconstructCommand(CLI::App& app, Action& action);
void addServeCommand(CLI::App& app, Action& action);
void addReplayCommand(CLI::App& app, Action& action);

}  // namespace usvs::app
