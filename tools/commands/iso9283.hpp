#pragma once
// pa10cal iso9283 plan / report share where the robot stands in the tracker frame.
#include "commands.hpp"

#include <optional>
#include <string>

namespace pa10::tools {

/// Where the robot stands in the tracker frame: a calibration's registered nominal model, or
/// the description's nominal one.
struct Registration {
  RobotDescription robot;
  ParamVector nominal;
  std::string source;
};
inline Registration registration(const RobotSource& robot, const std::optional<io::Calibration>& c) {
  if (c) return {c->robot, c->nominal_registered, "the registration of the calibration (its nominal_registered base pose)"};
  auto r = robot.load();
  const ParamVector p = r.nominal_parameters();
  return {std::move(r), p, "the nominal base pose of " + robot.path};
}

void add_iso9283_plan(CLI::App& iso9283, Action& run);
void add_iso9283_report(CLI::App& iso9283, Action& run);

}  // namespace pa10::tools
