#pragma once
// pa10cal's subcommands: one file each in this folder, each `add_<name>(app, run)` adding its
// subcommand (options bound into the library's …Options, its action set into `run`) and
// returning it; tools/pa10cal.cpp lists them with their help group. What several share is
// declared below.
#include "../common/cli.hpp"
#include "pa10/io/calibration_file.hpp"
#include "pa10/io/csv.hpp"

#include <string>
#include <vector>

namespace pa10::experiments {
struct EmbeddedOptions;
}

namespace pa10::tools {

using AddCommand = CLI::App* (*)(CLI::App&, Action&);

// Measure
CLI::App* add_ik(CLI::App& app, Action& run);
CLI::App* add_points(CLI::App& app, Action& run);
CLI::App* add_simulate(CLI::App& app, Action& run);
CLI::App* add_oi(CLI::App& app, Action& run);
CLI::App* add_select_points(CLI::App& app, Action& run);
CLI::App* add_campaign(CLI::App& app, Action& run);
CLI::App* add_plan(CLI::App& app, Action& run);
// Calibrate
CLI::App* add_calibrate(CLI::App& app, Action& run);
CLI::App* add_predict(CLI::App& app, Action& run);
CLI::App* add_robustness(CLI::App& app, Action& run);
CLI::App* add_validate(CLI::App& app, Action& run);
CLI::App* add_restation(CLI::App& app, Action& run);
// Compensate
CLI::App* add_correct(CLI::App& app, Action& run);
CLI::App* add_export_header(CLI::App& app, Action& run);
CLI::App* add_export_urdf(CLI::App& app, Action& run);
CLI::App* add_run(CLI::App& app, Action& run);
CLI::App* add_program(CLI::App& app, Action& run);
// Analyse
CLI::App* add_fk(CLI::App& app, Action& run);
CLI::App* add_describe(CLI::App& app, Action& run);
CLI::App* add_import(CLI::App& app, Action& run);
CLI::App* add_filter(CLI::App& app, Action& run);
CLI::App* add_kinematics_demo(CLI::App& app, Action& run);
CLI::App* add_experiment(CLI::App& app, Action& run);
CLI::App* add_select_experiment(CLI::App& app, Action& run);
CLI::App* add_demo(CLI::App& app, Action& run);
CLI::App* add_iso9283(CLI::App& app, Action& run);
// Hardware
CLI::App* add_drive(CLI::App& app, Action& run);
CLI::App* add_soak(CLI::App& app, Action& run);

/// --twin, --seed, --sim-pace, --arm, --clock on `cmd` (the commands that move the embedded arm).
void add_embedded_options(CLI::App& cmd, experiments::EmbeddedOptions& e);
/// pa10cal's context for `run` (the embedded default; pa10cal only).
RunCommandContext embedded_run_context();

/// The frame a targets file is in (--frame): tracker, the default of every command, or base.
enum class Frame { kTracker, kBase };
/// --frame on `cmd`, bound into `f`.
CLI::Option* add_frame_option(CLI::App& cmd, Frame& f, const std::string& help);
/// `points` in the tracker frame: as they are, or mapped from the base frame by the robot's
/// nominal base pose.
std::vector<Vector3d> in_tracker_frame(const RobotDescription& robot, std::vector<Vector3d> points, Frame f);

/// --external-joints and --pulses-per-degree on `cmd` (plan, filter): the arm's joints, 1-based,
/// that a controller of six robot axes (RAPID, KRL, INFORM) drives as its external axes, in its
/// order, bound into `joints` 0-based (io::axis_map); INFORM's pulses per degree of each axis.
void add_controller_axes_options(CLI::App& cmd, std::vector<int>& joints, std::vector<double>& pulses_per_unit);

/// Each row's time where table `t` has the calibration's time column (NaN: at the reference time).
std::vector<double> row_times(const io::Calibration& c, const io::CsvTable& t);

}  // namespace pa10::tools
