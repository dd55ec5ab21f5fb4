#pragma once
// Subcommand registration for the pa10cal CLI (one file per group of commands).
#include "pa10/compensator/robot.hpp"
#include "pa10/runtime/session.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pa10::experiments {
struct EmbeddedOptions;
}

namespace pa10::tools {

/// Every subcommand registers itself and sets `run` to its action when it is selected.
using Action = std::function<int()>;

void add_kinematics_commands(CLI::App& app, Action& run);
void add_calib_commands(CLI::App& app, Action& run);
void add_points_commands(CLI::App& app, Action& run);
void add_drive_commands(CLI::App& app, Action& run);
void add_campaign_commands(CLI::App& app, Action& run);
void add_run_commands(CLI::App& app, Action& run);
void add_iso9283_commands(CLI::App& app, Action& run);

/// Opens the link of a run (the returned pointer keeps the bus, or the embedded arm, alive).
using Connector = std::function<std::shared_ptr<runtime::ArmLink>(const RobotDescription&, const runtime::RunOptions&, bool need_tracker)>;
/// The production connector: SocketCAN on --can, the monotonic clock (pa10rt's only one).
Connector socketcan_connector();
/// What differs between `pa10cal run` and the pa10rt program: the default bus, options of
/// their own (pa10cal: the embedded arm's), and how the link is opened.
struct RunCommandContext {
  std::string default_can = "can0";
  std::string can_help = "SocketCAN interface (can0, vcan0, …)";
  std::function<void(CLI::App&)> add_options;
  Connector connect = socketcan_connector();
};
/// The real-time loop's options and action on `cmd` (pa10cal run, and the pa10rt program).
void setup_run_command(CLI::App& cmd, Action& run, const RunCommandContext& ctx);
/// --twin, --seed, --clock sim|wall on `cmd` (pa10cal's commands that move the arm).
void add_embedded_options(CLI::App& cmd, experiments::EmbeddedOptions& e);
/// pa10cal's context for `run` (the embedded default; pa10cal only).
RunCommandContext embedded_run_context();
/// The options every command that moves the arm shares (--can, --tracker, --cycle-us, speeds).
void add_run_options(CLI::App& cmd, runtime::RunOptions& o, const std::string& can_help);

/// --version, and --quiet (warnings and errors only: no progress, no information messages),
/// valid before or after the subcommand.
void add_global_options(CLI::App& app, const std::string& program);
/// The help grouped: every subcommand under measure, calibrate, compensate, analyse or hardware
/// (a subcommand without a group is a programming error, refused at start-up).
void group_commands(CLI::App& app);

/// A path as a page or a message shows it: a shipped file relative to the shipped data
/// ("twins/default.yaml (shipped)"), anything else as given. No machine's absolute path.
std::string display_path(const std::string& path);

/// Parse, run the selected action, and turn errors into one line on stderr and an exit code
/// (2: any pa10::Error: CAN, tracker, file or set-up; 3: anything unexpected).
int parse_and_run(CLI::App& app, Action& run, int argc, char** argv, const char* program);

/// A robot description given on the command line: a YAML file, or a URDF chain (`--robot
/// arm.urdf --base-link B --tip-link T [--reflector-in-tip x,y,z]`).
struct RobotSource {
  std::string path;
  std::string base_link, tip_link;
  std::vector<double> reflector_in_tip_m;
  std::vector<int> compliance;  ///< URDF: compliant joints (1-based)
  RobotDescription load() const;
};
/// --robot (with `help`), --base-link, --tip-link, --reflector-in-tip on `cmd`.
void add_robot_options(CLI::App& cmd, RobotSource& r, const std::string& help);
/// The same on a source of its own, `default_path` its default: load it in the command's callback.
std::shared_ptr<RobotSource> robot_option(CLI::App& cmd, const std::string& default_path, const std::string& help);

/// Default path of a shipped robot description (robots/<name>.yaml in the source tree).
std::string shipped_robot(const std::string& name);
/// Default path of the shipped digital twin (twins/default.yaml).
std::string shipped_twin();

}  // namespace pa10::tools
