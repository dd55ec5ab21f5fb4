// pa10cal: calibration and compensation of a 7-axis arm measured with a laser tracker.
#include "commands.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/drivers/can_bus.hpp"

#include <cstdio>
#include <exception>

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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return run ? run() : 0;
  } catch (const pa10::drivers::CanError& e) {
    std::fprintf(stderr, "pa10cal: CAN error: %s\n", e.what());
    return 2;
  } catch (const pa10::Error& e) {
    std::fprintf(stderr, "pa10cal: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pa10cal: unexpected error: %s\n", e.what());
    return 3;
  }
}
