// What the pa10cal and pa10rt programs share: the shipped files' paths, the error handling.
#include "cli.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/io/text_file.hpp"
#include "pa10/io/urdf_io.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/tracker_client.hpp"

#include "pa10/compensator/log.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <csignal>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <exception>

namespace pa10::tools {
namespace {
std::string joined(const JointVector& q) {
  std::string s;
  char b[32];
  for (int j = 0; j < q.size(); ++j) {
    std::snprintf(b, sizeof b, "%s%.4f", j ? "," : "", q[j]);
    s += b;
  }
  return s;
}
/// The text with every XML comment (<!-- ... -->, an unterminated one to the end) removed.
std::string without_xml_comments(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t open = text.find("<!--", at);
    if (open == std::string::npos) {
      out.append(text, at, std::string::npos);
      break;
    }
    out.append(text, at, open - at);
    const std::size_t close = text.find("-->", open + 4);
    if (close == std::string::npos) break;
    at = close + 3;
  }
  return out;
}
}  // namespace

bool is_urdf_file(const std::string& path) {
  const std::string l = io::ascii_lower(path);
  const std::string xacro_way_out =
      ": a xacro file; pa10cal reads URDF. Expand it first (with ROS: `xacro " + path +
      " > arm.urdf`, giving the macro's arguments), then give the .urdf to --robot";
  if (l.ends_with(".xacro")) throw Error("--robot " + path + xacro_way_out);
  // The whole text (a description is small): a URDF written by xacro keeps its xmlns:xacro
  // declaration, and often a macro call or a ${...} in a comment (example-robot-data's Talos,
  // TIAGo and PR2); what xacro must still expand is an element <xacro:...> or a ${...} outside
  // the comments.
  std::ifstream in(path);
  std::stringstream ss;
  if (in) ss << in.rdbuf();
  const std::string text = without_xml_comments(ss.str());
  const auto first = text.find_first_not_of(" \t\r\n");
  const bool xml = first != std::string::npos && text[first] == '<';
  if ((xml || l.ends_with(".urdf") || l.ends_with(".xml")) &&
      (text.find("<xacro:") != std::string::npos || text.find("${") != std::string::npos)) {
    throw Error("--robot " + path + xacro_way_out);
  }
  return l.ends_with(".urdf") || l.ends_with(".xml") || xml;
}

RobotDescription RobotSource::load() const {
  const bool urdf = is_urdf_file(path);
  RobotDescription r;
  if (!urdf) {
    if (!base_link.empty() || !tip_link.empty() || !reflector_in_tip_m.empty() || !compliance.empty()) {
      throw Error("--base-link, --tip-link, --reflector-in-tip and --compliance are for a URDF --robot (" + path +
                  " is a YAML description: its `compliance` key)");
    }
    r = io::load_robot_yaml(path);
  } else {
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
    r = urdf_loader(path, o);
  }
  if (off_axis_reflector_m > 0 && reflector_mover) {
    const Vector3d before = r.reflector_in_flange_m;
    if (const int joint = reflector_mover(r, off_axis_reflector_m); joint >= 0) {
      const Vector3d& after = r.reflector_in_flange_m;
      char b[512];
      std::snprintf(b, sizeof b,
                    ": the reflector at (%.1f, %.1f, %.1f) mm on the flange sits on joint %d's axis, which no campaign can "
                    "calibrate; here it is %.0f mm off that axis, at (%.1f, %.1f, %.1f) mm (%s)",
                    before.x() * 1e3, before.y() * 1e3, before.z() * 1e3, joint + 1, off_axis_reflector_m * 1e3, after.x() * 1e3,
                    after.y() * 1e3, after.z() * 1e3, urdf ? "--reflector-in-tip gives your own" : "its reflector_in_flange gives your own");
      log::info("robot", path + b);
    }
  }
  if (!workspace.empty()) {
    if (workspace.size() != 6) throw Error("--workspace: give lo_x,lo_y,lo_z,hi_x,hi_y,hi_z in m (base frame)");
    RobotDescription::Box b{Vector3d(workspace[0], workspace[1], workspace[2]), Vector3d(workspace[3], workspace[4], workspace[5])};
    if (!((b.hi_m - b.lo_m).array() > 0).all()) throw Error("--workspace: hi must exceed lo on every axis (lo_x,lo_y,lo_z,hi_x,hi_y,hi_z in m)");
    r.workspace = b;
  }
  if (!reference_posture.empty()) {
    if (static_cast<int>(reference_posture.size()) != r.joint_count()) {
      throw Error("--reference-posture: " + std::to_string(reference_posture.size()) + " values for the " +
                  std::to_string(r.joint_count()) + " joints of " + path + " (q1 is the first moving joint from the base; rad, m for a prismatic joint)");
    }
    r.reference_posture_rad = Eigen::Map<const Eigen::VectorXd>(reference_posture.data(), r.joint_count());
    if (const std::string why = posture_problem(r, r.reference_posture_rad); !why.empty()) throw Error("--reference-posture: " + why);
  } else if (urdf) {
    // A URDF has no working posture; its q = 0 is often outside the limits or singular.
    if (!posture_chooser) throw Error("--robot " + path + ": a URDF needs --reference-posture in this program");
    const auto had_box = r.workspace;
    posture_chooser(r);
    if (had_box) r.workspace = had_box;
    const RobotDescription::Box& b = *r.workspace;
    const Vector3d lo = 1e3 * b.lo_m, hi = 1e3 * b.hi_m;
    char box[256];
    std::snprintf(box, sizeof box, "%.3f,%.3f,%.3f,%.3f,%.3f,%.3f (m, base frame; %.0f x %.0f x %.0f mm)", b.lo_m.x(), b.lo_m.y(),
                  b.lo_m.z(), b.hi_m.x(), b.hi_m.y(), b.hi_m.z(), hi.x() - lo.x(), hi.y() - lo.y(), hi.z() - lo.z());
    log::info("robot", path + ": a URDF has no reference posture: chose --reference-posture " + joined(r.reference_posture_rad) +
                           " (rad) and " + (had_box ? "kept" : "chose") + " --workspace " + box +
                           "; give them to choose your own");
  }
  return r;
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
  cmd.add_option("--reference-posture", r.reference_posture,
                 "The arm's working posture, q1..qN in rad (m for a prismatic joint; q1 is the first moving joint from the base): "
                 "the IK's seed and the working box's centre. Default: the description's; a URDF has none, so one is chosen and printed")
      ->delimiter(',');
  cmd.add_option("--workspace", r.workspace,
                 "The working box, lo_x,lo_y,lo_z,hi_x,hi_y,hi_z in m, base frame (default: the description's, else one found around "
                 "the reference posture)")
      ->delimiter(',')
      ->expected(6);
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
  // The first word that is not an option must be a command: `pa10cal nosuchcommand --help` is an
  // error, not the main help (CLI11 answers --help before it looks at the word).
  // (A program without commands, pa10rt, has option values here instead.) The global options
  // before the command are flags (--quiet, --version): no value to mistake for a word.
  for (int i = 1; i < argc && !app.get_subcommands({}).empty(); ++i) {
    const std::string a = argv[i];
    if (a.empty() || a[0] == '-') continue;
    const auto named = app.get_subcommands([&](const CLI::App* c) { return c->check_name(a); });
    if (named.empty()) {
      std::string names;
      for (const CLI::App* c : app.get_subcommands([](const CLI::App*) { return true; })) names += (names.empty() ? "" : ", ") + c->get_name();
      std::fprintf(stderr, "%s: error: unknown command '%s' (commands: %s; `%s --help` says what each does)\n", program, a.c_str(),
                   names.c_str(), program);
      return 2;
    }
    break;
  }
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
