// pa10cal: calibration and compensation of a 7-axis arm measured with a laser tracker.
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "pa10cal: kinematic calibration and real-time compensation of a 7-axis arm (Mitsubishi "
      "PA10-7C by default) measured with a laser tracker.\n"
      "Files: joints CSV (q1_rad..q7_rad), positions CSV (x_mm,y_mm,z_mm, tracker frame), "
      "measurements CSV (both in one row). Frames and formats: docs/."};
  app.require_subcommand(1);
  pa10::tools::Action run;
  pa10::tools::add_kinematics_commands(app, run);
  pa10::tools::add_calib_commands(app, run);
  pa10::tools::add_points_commands(app, run);
  pa10::tools::add_drive_commands(app, run);
  pa10::tools::add_campaign_commands(app, run);
  pa10::tools::add_run_commands(app, run);
  pa10::tools::add_iso9283_commands(app, run);
  return pa10::tools::parse_and_run(app, run, argc, argv, "pa10cal");
}
