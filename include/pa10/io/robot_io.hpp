#pragma once
/// @file robot_io.hpp
/// Robot descriptions in YAML (format: docs/robot-description.md).
#include "pa10/compensator/robot.hpp"
#include "pa10/io/text_file.hpp"  // read_text_file

#include <string>

namespace pa10::io {

/// Load and validate a description; throws pa10::FileError naming file, line and field.
RobotDescription load_robot_yaml(const std::string& path);
/// Same, from text (`origin` names it in error messages). A reference posture outside the limits
/// is an error; one where the position Jacobian loses rank (posture_problem) too, unless
/// `check_singularity` is false (a calibration file's own description: it is what the
/// calibration was made with, and files written before the check must still load).
RobotDescription parse_robot_yaml(const std::string& text, const std::string& origin, bool check_singularity = true);
/// Write a description back as YAML (rad and m, full precision).
std::string robot_to_yaml(const RobotDescription& r);

/// Where the shipped robot descriptions and digital twins are (robots/, twins/): $PA10CAL_DATA_DIR
/// if set, else <directory of the running program>/../share/pa10cal — the install layout
/// (bin/ beside share/pa10cal/) and the build tree's (the build copies them to
/// <build>/share/pa10cal). Throws Error naming the places it looked when neither exists.
std::string shipped_data_dir();
/// A path as a page or a message shows it: a shipped file relative to the shipped data
/// ("twins/default.yaml (shipped)"), anything else as given. No machine's absolute path.
std::string display_path(const std::string& path);

}  // namespace pa10::io
