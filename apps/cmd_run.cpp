// usvs run: teach by showing at probe.desired, then servo from probe.initial; writes
// log.csv, summary.json, config.yaml and figures/ into the output folder.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.h"
#include "usvs/DataPaths.h"
#include "usvs/Error.h"
#include "usvs/IgtlConnection.h"
#include "usvs/IgtlRobot.h"
#include "usvs/IgtlScanner.h"
#include "usvs/IgtlTeaching.h"
#include "usvs/RunLog.h"
#include "usvs/ServoLoop.h"

namespace fs = std::filesystem;

namespace usvs::app {
namespace {

/** The Python that draws the time plots: $USVS_PYTHON, else the .venv of the data folder \p data
 *  (a source tree's, DataPaths.h), else python3 (an installed tree: it needs python/requirements.txt). */
std::string figurePython(const fs::path& data) {
  if (const char* env = std::getenv("USVS_PYTHON")) return env;
  const fs::path venv = data / ".venv" / "bin" / "python";
  return fs::exists(venv) ? venv.string() : "python3";
}

/** Runs `python -m usvs_tools.figures DIR` with the data folder's Python tools on PYTHONPATH;
 *  returns whether it succeeded (not when no data folder is found: the run's outputs stand). */
bool drawTimePlots(const fs::path& dir) {
  fs::path data;
  try {
    data = dataDir();
  } catch (const InputError& e) {
    std::cerr << "usvs: " << e.what() << "\n";
    return false;
  }
  const std::string command = "PYTHONPATH='" + (data / "python").string() + "' '" + figurePython(data) +
                              "' -m usvs_tools.figures '" + dir.string() + "' >&2";
  return std::system(command.c_str()) == 0;
}

/** HOST:PORT of \p option. \throws InputError naming it when malformed. */
std::pair<std::string, int> endpoint(const std::string& text, const std::string& option) {
  const auto colon = text.rfind(':');
  int port = 0;
  try {
    port = colon == std::string::npos ? 0 : std::stoi(text.substr(colon + 1));
  } catch (const std::exception&) {
    port = 0;
  }
  if (colon == std::string::npos || colon == 0 || port < 1 || port > 65535)
    throw InputError(option + " " + text, "HOST:PORT with a port in [1, 65535]");
  return {text.substr(0, colon), port};
}

/** The outputs of a run that are the same in process and over OpenIGTLink. */
int writeOutputs(const Config& config, const fs::path& dir, const Teaching& taught, const RunResult& result,
                 const StageTimer& timer, bool no_plots) {
  writeBScanFigures(dir.string(), taught, result);
  nlohmann::json summary = runSummary(config, taught, result, timer);
  std::ofstream(dir / "summary.json") << summary.dump(2) << "\n";
  if (!no_plots && !drawTimePlots(dir)) {
    summary["warnings"].push_back("the time plots could not be drawn (python -m usvs_tools.figures failed)");
    std::ofstream(dir / "summary.json") << summary.dump(2) << "\n";
  }
  std::cerr << "usvs: " << toString(result.status) << " after " << result.iterations << " iterations ("
            << result.message << "); outputs in " << dir.string() << "/" << std::endl;
  return result.status == RunStatus::converged ? 0 : 1;
}

/** `usvs run --igtl`: teaching and servo over OpenIGTLink (IgtlTeaching.h, docs/igtl.md). */
int runOverIgtl(const Config& config, const fs::path& dir, const std::string& igtl, const std::string& robot_endpoint,
                const std::string& video, bool no_plots) {
  if (config.model.kind == ModelKind::ground_truth)
    throw InputError(config.source_file + ": model.kind",
                     "ellipsoid or online with --igtl (ground_truth takes the normals of the simulated object)",
                     "ground_truth");
  const BScan desired = readDesiredImage(config, config.image, "the image section");
  const auto [host, port] = endpoint(igtl, "--igtl");
  std::string why;
  std::unique_ptr<IgtlConnection> images = IgtlConnection::connect(host, port, 10.0, &why);
  if (!images) {
    std::cerr << "usvs: connection_lost: " << why << std::endl;
    return 1;
  }
  std::unique_ptr<IgtlConnection> robot_link;
  if (!robot_endpoint.empty()) {
    const auto [robot_host, robot_port] = endpoint(robot_endpoint, "--igtl-robot");
    robot_link = IgtlConnection::connect(robot_host, robot_port, 10.0, &why);
    if (!robot_link) {
      std::cerr << "usvs: connection_lost: " << why << std::endl;
      return 1;
    }
  }
  const auto model = makeNormalModel(config.model, nullptr);
  StageTimer timer;
  Controller controller(config, *model, &timer);
  IgtlScanner scanner(config, *images);
  IgtlRobot robot(config, robot_link ? *robot_link : *images);
  RunResult result;
  if (!teachOverIgtl(config, controller, scanner, robot, desired, result, std::cerr)) {
    std::cerr << "usvs: " << toString(result.status) << ": " << result.message << std::endl;
    return 1;
  }
  const Teaching& taught = controller.teaching();
  std::ofstream(dir / "config.yaml") << toYaml(config);
  {
    CsvRunLog log((dir / "log.csv").string(), taught.measurement.s, featureCount(config.servo.features));
    if (video.empty()) {
      result = servo(controller, scanner, robot, &log, nullptr, timer);
    } else {
      RunVideo recorder(video, config.servo.rate_hz, config.image, taught.measurement.contour_px, log);
      result = servo(controller, scanner, robot, &recorder, nullptr, timer);
      recorder.close();
    }
  }
  return writeOutputs(config, dir, taught, result, timer, no_plots);
}

}  // namespace

void addRunCommand(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("run",
                                 "learn s* at probe.desired, then servo the probe from probe.initial; exit 0 "
                                 "when converged, 1 when not (summary.json says why), 2 on bad input");
  auto options = std::make_shared<ConfigOptions>();
  auto out = std::make_shared<std::string>();
  auto no_plots = std::make_shared<bool>(false);
  auto video = std::make_shared<std::string>();
  auto igtl = std::make_shared<std::string>();
  auto igtl_robot = std::make_shared<std::string>();
  options->add(*cmd);
  cmd->add_option("--out", *out, "output folder (default: out/<config name>)")->type_name("DIR");
  cmd->add_flag("--no-plots", *no_plots,
                "skip the time plots drawn by Python (for campaigns of many runs); the "
                "B-scans with their contours are still written to figures/");
  cmd->add_option("--video", *video, "also write a video of the run, contours drawn (Motion-JPEG AVI)")
      ->type_name("FILE.avi");
  cmd->add_option("--igtl", *igtl,
                  "servo a real (or `usvs serve`) scanner and robot over OpenIGTLink: the server's IMAGE frames in, "
                  "target poses and commands out (docs/igtl.md)")
      ->type_name("HOST:PORT");
  cmd->add_option("--igtl-robot", *igtl_robot, "with --igtl: send the commands to this endpoint instead")
      ->type_name("HOST:PORT");
  cmd->callback([=, &action] {
    action = [=] {
      const Config config = options->load();
      if (!video->empty()) {
        const fs::path parent = fs::absolute(*video).parent_path();
        if (fs::path(*video).extension() != ".avi" || !fs::is_directory(parent))
          throw InputError("--video " + *video, "a .avi file in an existing folder");
      }
      const fs::path dir = out->empty() ? fs::path("out") / fs::path(config.source_file).stem() : fs::path(*out);
      if (fs::exists(dir) && !fs::is_directory(dir)) throw InputError("--out " + dir.string(), "a folder", "a file");
      if (!igtl_robot->empty() && igtl->empty()) throw InputError("--igtl-robot " + *igtl_robot, "--igtl as well");
      if (!igtl->empty()) {
        std::error_code ec;
        fs::create_directories(dir / "figures", ec);
        if (ec) throw InputError("--out " + dir.string(), "a folder that can be created", ec.message());
        return runOverIgtl(config, dir, *igtl, *igtl_robot, *video, *no_plots);
      }
      Simulator simulator(config, &std::cerr);
      ServoLoop loop(config, simulator);
      const Teaching& taught = loop.teach();
      std::error_code ec;
      fs::create_directories(dir / "figures", ec);
      if (ec) throw InputError("--out " + dir.string(), "a folder that can be created", ec.message());
      std::ofstream(dir / "config.yaml") << toYaml(config);
      if (taught.near_singular)
        std::cerr << "usvs: warning: cond(L) at the desired pose is " << taught.cond_L
                  << ": near-singular desired section" << std::endl;
      RunResult result;
      {
        CsvRunLog log((dir / "log.csv").string(), taught.measurement.s, featureCount(config.servo.features));
        if (video->empty()) {
          result = loop.run(&log);
        } else {
          RunVideo recorder(*video, config.servo.rate_hz, config.image, taught.measurement.contour_px, log);
          result = loop.run(&recorder);
          recorder.close();
        }
      }
      return writeOutputs(config, dir, taught, result, loop.timer(), *no_plots);
    };
  });
}

}  // namespace usvs::app
