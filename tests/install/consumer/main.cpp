// Nominal FK of a robot description and the driver settings a run on it would use.
#include <pa10/io/robot_io.hpp>
#include <pa10/compensator/kinematics.hpp>
#include <pa10/runtime/session.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const auto robot = pa10::io::load_robot_yaml(argv[1]);
  const auto driver = pa10::runtime::driver_config(robot, 2000);
  const auto p = robot.nominal_model().position(robot.reference_posture_rad);
  std::printf("%s: reflector at (%.1f, %.1f, %.1f) mm; joint 1 limits [%.3f, %.3f] rad; cycle %ld us\n", robot.name.c_str(), p.x() * 1e3,
              p.y() * 1e3, p.z() * 1e3, driver.lower_rad[0], driver.upper_rad[0], static_cast<long>(driver.cycle_period.count()));
  return 0;
}
