// What the pa10cal and pa10rt programs share: the shipped files' paths, the error handling.
#include "cli.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/io/urdf_io.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/tracker_client.hpp"

#include "pa10/compensator/log.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <exception>

namespace pa10::tools {
RobotDescription RobotSource::load() const {
  const bool urdf = path.size() > 5 && path.compare(path.size() - 5, 5, ".urdf") == 0;
  if (!urdf) {
    if (!base_link.empty() || !tip_link.empty() || !reflector_in_tip_m.empty() || !compliance.empty()) {
      throw Error("--base-link, --tip-link, --reflector-in-tip and --compliance are for a URDF --robot (" + path +
                  " is a YAML description: its `compliance` key)");
    }
    return io::load_robot_yaml(path);
  }
  io::UrdfImportOptions o;
  o.base_link = base_link;
  o.tip_link = tip_link;
  o.compliance = compliance;
  if (!reflector_in_tip_m.empty()) {
    if (reflector_in_tip_m.size() != 3) throw Error("--reflector-in-tip: give x,y,z in m");
    o.reflector_in_tip_m = Vector3d(reflector_in_tip_m[0], reflector_in_tip_m[1], reflector_in_tip_m[2]);
  }
  if (!urdf_loader) {
    throw Error("--robot " + path + ": this program reads YAML descriptions only (it links no URDF parser); "
                "`pa10cal` reads the URDF, and the calibration file carries the description it made");
  }
  return urdf_loader(path, o);
}

void add_robot_options(CLI::App& cmd, RobotSource& r, const std::string& help) {
  cmd.add_option("--robot", r.path, help + " (YAML, or a URDF with --base-link and --tip-link)")->capture_default_str();
  cmd.add_option("--base-link", r.base_link, "URDF --robot: the link that is the robot's base frame");
  cmd.add_option("--tip-link", r.tip_link, "URDF --robot: the link the reflector is fixed to");
  cmd.add_option("--reflector-in-tip", r.reflector_in_tip_m, "URDF --robot: the reflector centre in the tip link's frame, x,y,z in m (default 0,0,0)")
      ->delimiter(',')
      ->expected(3);
  cmd.add_option("--compliance", r.compliance,
                 "URDF --robot: compliant joints, 1-based (their deflection follows the gravity torque of the links' <inertial> masses)")
      ->delimiter(',');
}

std::shared_ptr<RobotSource> robot_option(CLI::App& cmd, const std::string& help) {
  auto r = std::make_shared<RobotSource>();
  r->path = default_robot();
  add_robot_options(cmd, *r, help);
  return r;
}

std::string default_robot() {
  const std::string file = "robots/pa10-7c.yaml";
  try {
    return io::shipped_data_dir() + "/" + file;
  } catch (const Error&) {
    return file;  // the default shown by --help; using it names the missing file
  }
}
std::string shipped_twin() {
  try {
    return io::shipped_data_dir() + "/twins/default.yaml";
  } catch (const Error&) {
    return "twins/default.yaml";
  }
}

Connector socketcan_connector() {
  return [](const RobotDescription& robot, const runtime::RunOptions& o, bool) {
    auto s = std::make_shared<runtime::SocketCanLink>(runtime::open_socketcan_link(robot, o));
    return std::shared_ptr<runtime::ArmLink>(s, &s->link);
  };
}

void add_run_options(CLI::App& cmd, runtime::RunOptions& o, const std::string& can_help) {
  cmd.add_option("--can", o.can, can_help)->capture_default_str();
  cmd.add_option("--tracker", o.tracker, "tcp://HOST:PORT or serial:/dev/… (with loopback: the embedded emulator by default)");
  cmd.add_option("--cycle-us", o.cycle_us, "Bus cycle over SocketCAN (2000 on the PA10; longer only for slow test kernels)")
      ->check(CLI::Range(500, 100000))
      ->capture_default_str();
  cmd.add_option("--max-velocity", o.max_velocity_rad_s, "Joint velocity bound of joint-space moves, rad/s")
      ->check(CLI::Range(0.01, 3.0))
      ->capture_default_str();
  cmd.add_option("--readings", o.readings, "Tracker readings averaged per measured point")->check(CLI::Range(1, 100))->capture_default_str();
}

void add_global_options(CLI::App& app, const std::string& program) {
  app.set_version_flag("--version", program + " " + PA10CAL_VERSION);
  app.add_flag_callback("-q,--quiet", [] { log::set_level(log::Level::kWarning); },
                        "Print warnings and errors only (no progress, no information messages)");
  app.fallthrough();  // --quiet after the subcommand too
}

namespace {
/// The main help lists the groups in the order of the work (CLI11 lists them in the order of
/// their first subcommand).
class GroupedFormatter : public CLI::Formatter {
 public:
  explicit GroupedFormatter(std::vector<std::string> groups) : groups_(std::move(groups)) {}
  std::string make_subcommands(const CLI::App* app, CLI::AppFormatMode mode) const override {
    if (mode != CLI::AppFormatMode::Normal || app->get_parent() != nullptr) return CLI::Formatter::make_subcommands(app, mode);
    std::string out;
    for (const std::string& g : groups_) {
      const auto subs = app->get_subcommands([g](const CLI::App* s) { return s->get_group() == g; });
      if (subs.empty()) continue;
      out += std::string("\n") + g + ":\n";
      for (const CLI::App* s : subs) out += make_subcommand(s);
    }
    return out;
  }

 private:
  std::vector<std::string> groups_;
};
}  // namespace

namespace {
/// The help shows a shipped file's default as the file, not as this machine's path to it.
void relative_defaults(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) {
    const std::string d = opt->get_default_str();
    if (!d.empty() && io::display_path(d) != d) opt->default_str(io::display_path(d));
  }
  for (CLI::App* sub : app.get_subcommands({})) relative_defaults(*sub);
}
}  // namespace

void group_commands(CLI::App& app, const std::vector<std::string>& groups) {
  for (CLI::App* sub : app.get_subcommands({})) {
    if (std::find(groups.begin(), groups.end(), sub->get_group()) == groups.end()) {
      throw std::logic_error(app.get_name() + ": subcommand " + sub->get_name() + " has no help group");
    }
  }
  app.formatter(std::make_shared<GroupedFormatter>(groups));
  relative_defaults(app);
}

namespace {
std::atomic<bool> g_stop{false};
void on_stop_signal(int) { g_stop = true; }
}  // namespace

const std::atomic<bool>& stop_on_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  return g_stop;
}

int parse_and_run(CLI::App& app, Action& run, int argc, char** argv, const char* program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run ? run() : 0;
  } catch (const Error& e) {  // the one root: CanError, TrackerError, FileError, …
    const char* kind = dynamic_cast<const drivers::CanError*>(&e)       ? "CAN error"
                       : dynamic_cast<const drivers::TrackerError*>(&e) ? "tracker error"
                                                                         : "error";
    std::fprintf(stderr, "%s: %s: %s\n", program, kind, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: unexpected error: %s\n", program, e.what());
    return 3;
  }
}
}  // namespace pa10::tools
