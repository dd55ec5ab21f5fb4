// pa10cal: calibration and compensation of a serial arm measured with a laser tracker.
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "pa10cal: kinematic calibration and real-time compensation of a serial arm (1-8 joints; the Mitsubishi "
      "PA10-7C by default) measured with a laser tracker.\n"
      "Files: joints CSV (q1_rad..qN_rad, N the arm's joints: q1 is the first joint of the description, the base's), "
      "positions CSV (x_mm,y_mm,z_mm, tracker frame), measurements CSV (both in one row). Frames and formats: docs/."};
  app.require_subcommand(1);
  pa10::tools::add_global_options(app, "pa10cal");
  pa10::tools::Action run;
  pa10::tools::add_kinematics_commands(app, run);
  pa10::tools::add_calib_commands(app, run);
  pa10::tools::add_points_commands(app, run);
  pa10::tools::add_drive_commands(app, run);
  pa10::tools::add_campaign_commands(app, run);
  pa10::tools::add_run_commands(app, run);
  pa10::tools::add_iso9283_commands(app, run);
  pa10::tools::group_commands(app);
  return pa10::tools::parse_and_run(app, run, argc, argv, "pa10cal");
}
