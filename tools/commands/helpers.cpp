// What several of pa10cal's subcommands share: the frame of a targets file, text output, a
// calibration's time column, a posture from the command line.
#include "commands.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

namespace pa10::tools {

CLI::Option* add_frame_option(CLI::App& cmd, Frame& f, const std::string& help) {
  return add_enum_option(cmd, "--frame", f, {{"tracker", Frame::kTracker}, {"base", Frame::kBase}}, help);
}

void add_controller_axes_options(CLI::App& cmd, std::vector<int>& joints, std::vector<double>& pulses_per_unit) {
  cmd.add_option_function<std::vector<int>>(
         "--external-joints",
         [&joints](const std::vector<int>& v) {
           joints.clear();
           for (const int j : v) joints.push_back(j - 1);
         },
         "For RAPID, KRL and INFORM, whose joint targets hold six robot axes and then external ones: the arm's joints "
         "(1-based, comma-separated) the controller drives as its external axes (eax_a.., E1.., Yaskawa's E), in its order. "
         "Default for an arm of seven driven joints: its first prismatic joint (a track), else its third (ABB's seven-axis arms "
         "hold it in eax_a, KUKA's LBR calls it E1, Yaskawa's seven-axis arms E); locked joints are no axis")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  cmd.add_option("--pulses-per-degree", pulses_per_unit,
                 "INFORM (.JBI) pulse positions: the encoder pulses per degree (per mm for a linear axis) of each of the "
                 "controller's axes, comma-separated in its order (S, L, U, R, B, T, then E): its pulse-to-angle parameters")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
}

std::vector<Vector3d> in_tracker_frame(const RobotDescription& robot, std::vector<Vector3d> points, Frame f) {
  if (f == Frame::kBase) points = calib::transform(calib::tracker_from_base(robot.nominal_parameters()), points);
  return points;
}

std::vector<double> row_times(const io::Calibration& c, const io::CsvTable& t) {
  std::string col = c.drift.active() ? c.drift.time_column : "";
  if (col.empty() && c.temporal_residual) col = c.temporal_residual->time_column;
  std::vector<double> out(t.size(), std::nan(""));
  if (col.empty() || !t.has_column(col)) return out;
  const int k = t.column(col);
  for (std::size_t r = 0; r < t.size(); ++r) out[r] = t.number(r, k);
  return out;
}

}  // namespace pa10::tools
