#pragma once
// What the pa10cal and pa10rt programs share: the robot options, the run options, the global
// options, the grouped help, the error handling, the stop signal. pa10rt's sources (this folder
// and tools/pa10rt.cpp) may use only the online rooms (docs/architecture.md).
#include "pa10/compensator/names.hpp"
#include "pa10/compensator/robot.hpp"
#include "pa10/io/urdf_io.hpp"  // UrdfImportOptions (the declarations only: no urdfdom)
#include "pa10/runtime/session.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <functional>
#include <utility>
#include <memory>
#include <string>
#include <vector>

namespace pa10::tools {

/// Every subcommand registers itself and sets `run` to its action when it is selected.
using Action = std::function<int()>;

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
/// The options every command that moves the arm shares (--can, --tracker, --cycle-us, speeds).
void add_run_options(CLI::App& cmd, runtime::RunOptions& o, const std::string& can_help);

/// --version, and --quiet (warnings and errors only: no progress, no information messages),
/// valid before or after the subcommand.
void add_global_options(CLI::App& app, const std::string& program);
/// The help grouped in the order of the work: `groups` in the order given, every subcommand of
/// `app` in one of them (a subcommand without a group is a programming error, refused at
/// start-up); the defaults that are shipped files shown relative to the shipped data.
void group_commands(CLI::App& app, const std::vector<std::string>& groups);

/// Parse, run the selected action, and turn errors into one line on stderr and an exit code
/// (2: any pa10::Error: CAN, tracker, file or set-up; 3: anything unexpected).
int parse_and_run(CLI::App& app, Action& run, int argc, char** argv, const char* program);

/// SIGINT and SIGTERM raise the returned flag (the arm is held and switched off by whoever
/// watches it); installed by the commands that move the arm.
const std::atomic<bool>& stop_on_signals();

/// An enum option bound straight into `value`, its names from the library's table (name ->
/// value); the help lists them and the default, a name not in it is refused naming the allowed
/// ones ("--arm: unknown name 'x' (auto|pa10-can|simulated)").
template <class E>
CLI::Option* add_enum_option(CLI::App& cmd, const std::string& flag, E& value, const std::vector<std::pair<std::string, E>>& names,
                             const std::string& help) {
  const EnumNames<E> table{"name", names};
  std::string list;
  for (const auto& [n, v] : names) list += (list.empty() ? "" : "|") + n;
  const std::string current = table.name(value);
  return cmd
      .add_option_function<std::string>(
          flag,
          [&value, table, list, flag](const std::string& s) {
            const E* v = table.find(s);
            if (!v) throw CLI::ValidationError(flag, "unknown name '" + s + "' (" + list + ")");
            value = *v;
          },
          help + " (default: " + current + ")")
      ->option_text(list);
}
template <class E>
CLI::Option* add_enum_option(CLI::App& cmd, const std::string& flag, E& value, const EnumNames<E>& names, const std::string& help) {
  return add_enum_option(cmd, flag, value, names.table, help);
}

/// An option a library parser reads (a small grammar such as --drift's), bound straight into the
/// options: a bad text is refused by CLI11 naming the flag and the parser's message; the help's
/// default is the value's to_string().
template <class T, class Parse>
CLI::Option* add_parsed_option(CLI::App& cmd, const std::string& flag, T& value, Parse parse, const std::string& help) {
  return cmd
      .add_option_function<std::string>(
          flag,
          [&value, parse, flag](const std::string& s) {
            try {
              value = parse(s);
            } catch (const std::exception& e) {
              throw CLI::ValidationError(flag, e.what());
            }
          },
          help)
      ->default_str(value.to_string());
}

/// A robot description given on the command line: a YAML file, or a URDF chain (`--robot
/// arm.urdf --base-link B --tip-link T [--reflector-in-tip x,y,z]`; a file named .urdf or .xml,
/// or whose text starts with `<`), with the reference posture and the working box given on the
/// command line for either kind.
struct RobotSource {
  std::string path;
  std::string base_link, tip_link;
  std::vector<double> reflector_in_tip_m;
  std::vector<int> compliance;  ///< URDF: compliant joints (1-based)
  std::vector<double> reference_posture;  ///< --reference-posture: N values, rad (m for a prismatic joint)
  std::vector<double> workspace;          ///< --workspace: lo x,y,z then hi x,y,z, m, base frame
  /// > 0 (the demo): a reflector on the last joint's axis, which no campaign can calibrate and
  /// `calibrate` refuses, is moved this far off it (calib::reflector_off_axis) and the move said,
  /// before a working posture is chosen. 0: the description's reflector as it is.
  double off_axis_reflector_m = 0;
  /// Load, apply the flags, check the reference posture (limits, singularity). A URDF gives no
  /// reference posture: without --reference-posture one is chosen (posture_chooser) and said.
  RobotDescription load() const;
  /// How a URDF is read: set by a program that links URDF import (pa10cal: io::load_robot_urdf);
  /// without one (pa10rt, online: no urdfdom) a URDF --robot is refused with the way out.
  static inline RobotDescription (*urdf_loader)(const std::string& path, const io::UrdfImportOptions& o) = nullptr;
  /// How a working posture and box are chosen for a URDF without --reference-posture (pa10cal:
  /// calib::choose_working_posture); it sets the description's reference posture and, unless
  /// --workspace gave one, its workspace.
  static inline void (*posture_chooser)(RobotDescription& r) = nullptr;
  /// How off_axis_reflector_m moves a reflector on the last joint's axis (pa10cal:
  /// calib::reflector_off_axis); returns the joint whose axis it was on, or -1 (not on one: unchanged).
  static inline int (*reflector_mover)(RobotDescription& r, double offset_m) = nullptr;
};
/// The file names a URDF: .urdf or .xml (any case), or text starting with `<`. A xacro file
/// (.xacro, or `xacro:` elements) is refused with the way out.
bool is_urdf_file(const std::string& path);
/// --robot (with `help`), --base-link, --tip-link, --reflector-in-tip on `cmd`.
void add_robot_options(CLI::App& cmd, RobotSource& r, const std::string& help);
/// The same on a source of its own (the shipped default arm its default): load it in the
/// command's callback.
std::shared_ptr<RobotSource> robot_option(CLI::App& cmd, const std::string& help);

/// The shipped default arm's description (the embedded default's: robots/pa10-7c.yaml), the
/// default of every --robot.
std::string default_robot();
/// Default path of the shipped digital twin (twins/default.yaml).
std::string shipped_twin();

}  // namespace pa10::tools
