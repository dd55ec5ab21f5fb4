#pragma once
/// @file robot_io.hpp
/// Robot descriptions in YAML (format: docs/robot-description.md).
#include "pa10/compensator/robot.hpp"

#include <string>

namespace pa10::calib {

/// Load and validate a description; throws pa10::FileError naming file, line and field.
RobotDescription load_robot_yaml(const std::string& path);
/// Same, from text (`origin` names it in error messages).
RobotDescription parse_robot_yaml(const std::string& text, const std::string& origin);
/// Write a description back as YAML (rad and m, full precision).
std::string robot_to_yaml(const RobotDescription& r);

}  // namespace pa10::calib
