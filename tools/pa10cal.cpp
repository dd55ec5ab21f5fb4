// pa10cal: calibration and compensation of a serial arm measured with a laser tracker.
#include "commands/commands.hpp"
#include "pa10/calib/input_checks.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/io/urdf_io.hpp"

namespace {
using namespace pa10::tools;

/// Every subcommand with its help group, in the order the help lists them (tools/commands/, one
/// file each).
struct Command {
  const char* group;
  AddCommand add;
};
const Command kCommands[] = {
    {"Measure", add_ik},         {"Measure", add_points},          {"Measure", add_simulate},
    {"Measure", add_oi},         {"Measure", add_select_points},   {"Measure", add_campaign},
    {"Measure", add_plan},       {"Measure", add_import},
    {"Calibrate", add_calibrate}, {"Calibrate", add_predict},      {"Calibrate", add_robustness},
    {"Calibrate", add_validate}, {"Calibrate", add_restation},
    {"Compensate", add_correct}, {"Compensate", add_filter},        {"Compensate", add_export_header}, {"Compensate", add_export_urdf},
    {"Compensate", add_run},     {"Compensate", add_program},
    {"Analyse", add_fk},         {"Analyse", add_describe},        {"Analyse", add_kinematics_demo}, {"Analyse", add_experiment},
    {"Analyse", add_select_experiment}, {"Analyse", add_demo},     {"Analyse", add_iso9283},
    {"Hardware", add_drive},     {"Hardware", add_soak},
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "pa10cal: kinematic calibration and real-time compensation of a serial arm (1-8 joints; the Mitsubishi "
      "PA10-7C by default) measured with a laser tracker.\n"
      "Files: joints CSV (q1_rad..qN_rad, N the arm's joints: q1 is the first joint of the description, the base's), "
      "positions CSV (x_mm,y_mm,z_mm, tracker frame), measurements CSV (both in one row). Frames and formats: docs/."};
  app.require_subcommand(1);
  add_global_options(app, "pa10cal");
  RobotSource::urdf_loader = pa10::io::load_robot_urdf;
  RobotSource::posture_chooser = [](pa10::RobotDescription& r) {
    const auto c = pa10::calib::choose_working_posture(r);
    r.reference_posture_rad = c.posture_rad;
    r.workspace = c.box;
  };
  RobotSource::reflector_mover = [](pa10::RobotDescription& r, double offset_m) {
    const auto axis = pa10::calib::last_axis_of(r);
    if (!axis || axis->reflector_distance_m >= pa10::calib::InputCheckOptions{}.min_reflector_offset_m) return -1;
    r.reflector_in_flange_m = pa10::calib::reflector_off_axis(r, *axis, offset_m);
    return axis->joint;
  };
  Action run;
  for (const Command& c : kCommands) c.add(app, run)->group(c.group);
  group_commands(app, {"Measure", "Calibrate", "Compensate", "Analyse", "Hardware"});
  return parse_and_run(app, run, argc, argv, "pa10cal");
}
