#include "pa10/compensator/robot.hpp"

#include <stdexcept>

namespace pa10 {

ChainStructure RobotDescription::structure() const {
  if (joints.empty() || joints.size() > static_cast<std::size_t>(kMaxJoints)) {
    throw std::invalid_argument("a robot has 1 to " + std::to_string(kMaxJoints) + " joints, not " +
                                std::to_string(joints.size()));
  }
  std::array<JointStructure, kMaxJoints> js{};
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const JointDescription& d = joints[j];
    JointStructure& s = js[j];
    s.type = d.type;
    s.convention = d.convention;
    s.locked = d.locked;
    s.locked_value = d.locked_value;
    s.axis = d.axis;
    s.gravity_offset_rad = d.gravity_offset_rad;
    if (d.periods.size() > static_cast<std::size_t>(kMaxPeriods)) {
      throw std::invalid_argument("joint " + std::to_string(j + 1) + ": at most " + std::to_string(kMaxPeriods) +
                                  " transmission periods");
    }
    s.periods = static_cast<int>(d.periods.size());
    for (std::size_t k = 0; k < d.periods.size(); ++k) s.period[k] = d.periods[k];
  }
  return ChainStructure(joint_count(), js, ChainStructure::compliance_terms(compliance));
}

ParamVector RobotDescription::nominal_parameters() const {
  const ChainStructure s = structure();
  ParamVector p = ParamVector::Zero(s.size());
  for (int i = 0; i < 6; ++i) p[i] = base_in_tracker[static_cast<std::size_t>(i)];
  for (int j = 0; j < s.joints(); ++j) {
    const JointDescription& d = joints[static_cast<std::size_t>(j)];
    if (d.convention == Convention::kPlacement) {
      for (int k = 0; k < 6; ++k) p[s.joint_param(j, k)] = d.placement[static_cast<std::size_t>(k)];
      continue;
    }
    p[s.joint_param(j, 0)] = d.theta_offset_rad;
    p[s.joint_param(j, 1)] = d.d_m;
    p[s.joint_param(j, 2)] = d.a_m;
    p[s.joint_param(j, 3)] = d.alpha_rad;
    if (d.convention == Convention::kHayati) p[s.joint_param(j, 4)] = d.beta_rad;
  }
  p.segment<3>(s.reflector()) = reflector_in_flange_m;
  return p;
}

JointVector RobotDescription::lower_limits() const {
  JointVector v(joint_count());
  for (int j = 0; j < joint_count(); ++j) v[j] = joints[static_cast<std::size_t>(j)].lower_rad;
  return v;
}

JointVector RobotDescription::upper_limits() const {
  JointVector v(joint_count());
  for (int j = 0; j < joint_count(); ++j) v[j] = joints[static_cast<std::size_t>(j)].upper_rad;
  return v;
}

JointVector RobotDescription::reference() const {
  if (reference_posture_rad.size() == joint_count()) return reference_posture_rad;
  JointVector v = JointVector::Zero(joint_count());
  for (int j = 0; j < joint_count(); ++j) {
    if (joints[static_cast<std::size_t>(j)].locked) v[j] = joints[static_cast<std::size_t>(j)].locked_value;
  }
  return v;
}

}  // namespace pa10
