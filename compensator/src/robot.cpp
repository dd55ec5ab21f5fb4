#include "pa10/compensator/robot.hpp"

namespace pa10 {

ParamVector RobotDescription::nominal_parameters() const {
  ParamVector p = ParamVector::Zero();
  for (int i = 0; i < 6; ++i) p[i] = base_in_tracker[i];
  for (int j = 0; j < kNumJoints; ++j) {
    p[param::dh(j, param::kTheta)] = joints[j].theta_offset_rad;
    p[param::dh(j, param::kD)] = joints[j].d_m;
    p[param::dh(j, param::kA)] = joints[j].a_m;
    p[param::dh(j, param::kAlpha)] = joints[j].alpha_rad;
  }
  p.segment<3>(param::kReflector) = reflector_in_flange_m;
  return p;
}

Vector7d RobotDescription::lower_limits() const {
  Vector7d v;
  for (int j = 0; j < kNumJoints; ++j) v[j] = joints[j].lower_rad;
  return v;
}

Vector7d RobotDescription::upper_limits() const {
  Vector7d v;
  for (int j = 0; j < kNumJoints; ++j) v[j] = joints[j].upper_rad;
  return v;
}

}  // namespace pa10
