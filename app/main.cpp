// The idog program: the command line only. Each subcommand lives in its own file; CLI11 is
// confined to this translation unit because it is slow to compile.
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "app/allocator_tuning.hpp"
#include "app/bus/journal.hpp"
#include "app/commands/calibrate.hpp"
#include "app/commands/config_command.hpp"
#include "app/commands/guide_app.hpp"
#include "app/commands/selftest.hpp"
#include "app/commands/sim_command.hpp"
#include "app/commands/vp_command.hpp"
#include "app/paths.hpp"
#include "devices/create/crash_stop.hpp"

namespace {
constexpr const char* kConfigHelp =
    "Config file (TOML); default: the first of ~/.config/idog/idog.toml, /etc/idog/idog.toml "
    "and the shipped simulated world";

// The config named, or the one found (app/paths.hpp); which, on stderr, when it was looked for.
std::string ConfigToUse(const std::string& given) {
  if (!given.empty()) return given;
  std::string found = idog::app::DefaultConfigPath();
  std::cerr << "idog: config " << found << "\n";
  return found;
}
}  // namespace

int main(int argc, char** argv) {
  using idog::app::VpCommandArgs;
  CLI::App app{"iDog: a guide robot for blind and low-vision people"};
  app.set_version_flag("--version", std::string("idog ") + IDOG_VERSION +
                                        "\nCopyright the iDog authors. GNU GPL version 3 or later "
                                        "(LICENSE); no warranty.");
  app.require_subcommand(1);

  VpCommandArgs vp;
  std::string method = "robust";
  bool outdoor = false;
  std::vector<double> principal_point;
  CLI::App* vp_cmd =
      app.add_subcommand("vp", "Find the vanishing point in images (the paper's vision pipeline)");
  vp_cmd->add_option("images", vp.images, "Image files (PNG, JPEG, ...)")->required();
  vp_cmd->add_flag("--json", vp.json, "One JSON object per image per line");
  vp_cmd->add_option("--overlay", vp.overlay_dir, "Write an overlay PNG per image into DIR");
  vp_cmd->add_flag("--sequence", vp.sequence,
                   "Treat the images as frames of one video (median of the last frames)");
  vp_cmd->add_flag("--outdoor", outdoor, "Outdoor scene: process only the lower half");
  vp_cmd->add_option("--method", method, "robust (default) or paper")
      ->check(CLI::IsMember({"robust", "paper"}));
  vp_cmd
      ->add_option("--principal-point", principal_point,
                   "Principal point X Y in pixels (default: the image centre)")
      ->expected(2);

  idog::app::SimCommandArgs sim;
  CLI::App* sim_cmd = app.add_subcommand(
      "sim", "Run a scenario in the simulated world: the whole guide loop, closed");
  sim_cmd->add_option("--scenario", sim.scenario_paths,
                      "Scenario file (TOML); several: one journey through their worlds in order");
  sim_cmd->add_option("--random", sim.random_seed,
                      "A random world from this seed (after any --scenario)");
  sim_cmd->add_option("--floor-plan", sim.floor_plan_path,
                      "With --random: draw the things on this map scenario's floor plan and route");
  sim_cmd->add_option("--texture-seed", sim.texture_seed,
                      "What the camera sees of the walls and floor from this seed instead of the "
                      "scenario's (nothing else changes)");
  sim_cmd->add_option("--trace", sim.trace_path,
                      "Write the run, one row per control period (t, pose, state, speed), as CSV");
  sim_cmd->add_option("--save-scenario", sim.save_scenario_path,
                      "Write the scenario run (e.g. a random one) to this file");
  sim_cmd->add_option("--loop-hours", sim.loop_hours,
                      "Go round the scenarios' worlds for this many simulated hours (a soak)");
  sim_cmd->add_option("--config", sim.config_path,
                      "The caregiver's config to run with (default: every default, autostart on)");
  sim_cmd->add_flag("--json", sim.json, "Print the run's figures as one JSON object");
  sim_cmd->add_option("--plot", sim.plot_path, "Write the run seen from above to this PNG");
  sim_cmd->add_option("--video", sim.video_path,
                      "Write the camera frames with the vision overlay (AVI)");
  sim_cmd->add_flag("--realtime", sim.realtime, "Pace the run to the wall clock");

  std::string run_config;
  std::optional<double> run_duration;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Guide: the whole robot, from the config (default: the simulated world)");
  run_cmd->add_option("--config", run_config, kConfigHelp);
  run_cmd->add_option("--duration", run_duration, "Stop after this many seconds");
  std::string run_record;
  run_cmd->add_option("--record", run_record,
                      "Keep the session in this folder: frames, scans, commands, events");

  idog::app::DaemonOptions daemon;
  std::string daemon_config;
  CLI::App* daemon_cmd = app.add_subcommand(
      "daemon", "Run one module in this process, talking to the others over LCM");
  daemon_cmd
      ->add_option("module", daemon.module, "vision, laser, controller, robot, handle or speech")
      ->required();
  daemon_cmd->add_option("--config", daemon_config, kConfigHelp);
  daemon_cmd->add_option("--duration", daemon.duration_s, "Stop after this many seconds");
  daemon_cmd->add_flag("--replay", daemon.replay,
                       "Take a recorded session (lcm-logplayer): accept its old timestamps");

  std::string key_file;
  CLI::App* keygen_cmd = app.add_subcommand(
      "keygen", "Make a new key file for the LCM bus (mode 0600; share it with every machine)");
  keygen_cmd->add_option("file", key_file, "The key file to create")->required();
  std::string key_owner;
  keygen_cmd->add_option("--owner", key_owner,
                         "Give it to this user (USER or USER:GROUP), e.g. the service's: idog");

  std::string selftest_config;
  bool selftest_json = false;
  CLI::App* selftest_cmd =
      app.add_subcommand("selftest", "Check every configured device and pipeline, headless");
  selftest_cmd->add_option("--config", selftest_config,
                           kConfigHelp);
  selftest_cmd->add_flag("--json", selftest_json,
                         "One JSON object: {passed, checks: [{name, passed, detail, ms}]}");
  bool selftest_daemon = false;
  selftest_cmd->add_flag("--daemon", selftest_daemon,
                         "Also the LCM bus that `idog daemon` uses (its key file and group)");

  std::string stop_port, stop_config, stop_module, stop_mode;
  CLI::App* stop_cmd = app.add_subcommand(
      "base-stop", "Stop the robot base now, from outside any running idog (systemd's ExecStopPost)");
  stop_cmd->add_option("--port", stop_port, "The Create's serial port");
  stop_cmd->add_option("--config", stop_config, "Take the port and the stop mode from this config");
  stop_cmd->add_option("--module", stop_module,
                       "Only when this module drives the base (the daemon unit's instance)");
  stop_cmd->add_option("--mode", stop_mode, "The OI mode to leave it in: passive or safe")
      ->check(CLI::IsMember({"passive", "safe"}));

  idog::app::CalibrateArgs calibrate;
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate",
      "Measure the laser's turn and the camera's tilt and field of view, in a straight corridor");
  calibrate_cmd->add_option("--config", calibrate.config_path,
                            "Config file (TOML): its devices, and the calibration it has now");
  calibrate_cmd->add_option("--scenario", calibrate.scenario_path,
                            "In the simulated world of this scenario instead (a rehearsal)");
  calibrate_cmd->add_flag("--json", calibrate.json, "The figures as one JSON object");

  std::string config_file;
  CLI::App* config_cmd = app.add_subcommand("config", "Work with config files");
  config_cmd->require_subcommand(1);
  CLI::App* check_cmd =
      config_cmd->add_subcommand("check", "Validate a config file and list every problem");
  check_cmd->add_option("file", config_file, "The config file (TOML)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : idog::app::kExitUsage;
  }

  idog::app::UseJournalPriorities();
  idog::app::TuneAllocatorForFrames();
  idog::devices::create::InstallCrashStop();
  if (vp_cmd->parsed()) {
    const auto parsed = idog::nav::ParseVpMethod(method);
    vp.options = parsed == idog::nav::VpMethod::kPaper ? idog::nav::VpOptions::Paper()
                                                       : idog::nav::VpOptions::Robust();
    if (outdoor) vp.options.scene = idog::nav::VpScene::kOutdoor;
    if (principal_point.size() == 2) {
      vp.options.principal_point_px = cv::Point2d(principal_point[0], principal_point[1]);
    }
    return idog::app::RunVpCommand(vp, std::cout, std::cerr);
  }
  if (sim_cmd->parsed()) return idog::app::RunSimCommand(sim, std::cout, std::cerr);
  if (run_cmd->parsed()) {
    idog::app::RunOptions options;
    options.duration_s = run_duration;
    options.record_dir = run_record;
    return idog::app::RunGuide(ConfigToUse(run_config), options, std::cout, std::cerr);
  }
  if (daemon_cmd->parsed())
    return idog::app::RunDaemon(ConfigToUse(daemon_config), daemon, std::cout, std::cerr);
  if (keygen_cmd->parsed()) {
    if (const auto s = idog::app::MakeKeyFile(key_file, key_owner); !s.ok()) {
      std::cerr << idog::app::Priority(idog::app::LogLevel::kError) << "idog: " << s.message()
                << "\n";
      return 1;
    }
    std::cout << "idog: wrote a new key to " << key_file
              << (key_owner.empty() ? "" : ", readable only by " + key_owner)
              << "; copy it to every machine of the robot, readable only by the service user\n";
    return 0;
  }
  if (selftest_cmd->parsed())
    return idog::app::RunSelftest(ConfigToUse(selftest_config), selftest_json, std::cout, std::cerr,
                                  selftest_daemon);
  if (stop_cmd->parsed()) {
    return idog::app::RunBaseStop({stop_port, stop_config, stop_module, stop_mode}, std::cout,
                                  std::cerr);
  }
  if (calibrate_cmd->parsed()) return idog::app::RunCalibrate(calibrate, std::cout, std::cerr);
  if (check_cmd->parsed()) return idog::app::RunConfigCheck(config_file, std::cout, std::cerr);
  return idog::app::kExitUsage;
}
