#pragma once
// Subcommand registration for the pa10cal CLI (one file per group of commands).
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace pa10::tools {

/// Every subcommand registers itself and sets `run` to its action when it is selected.
using Action = std::function<int()>;

void add_kinematics_commands(CLI::App& app, Action& run);
void add_calib_commands(CLI::App& app, Action& run);
void add_points_commands(CLI::App& app, Action& run);
void add_drive_commands(CLI::App& app, Action& run);
void add_campaign_commands(CLI::App& app, Action& run);
void add_run_commands(CLI::App& app, Action& run);
/// The real-time loop's options and action on `cmd` (pa10cal run, and the pa10rt program).
void setup_run_command(CLI::App& cmd, Action& run);

/// Parse, run the selected action, and turn errors into one line on stderr and an exit code
/// (2: CAN, file or set-up error; 3: anything unexpected).
int parse_and_run(CLI::App& app, Action& run, int argc, char** argv, const char* program);

/// Default path of a shipped robot description (robots/<name>.yaml in the source tree).
std::string shipped_robot(const std::string& name);
/// Default path of the shipped digital twin (twins/default.yaml).
std::string shipped_twin();

}  // namespace pa10::tools
