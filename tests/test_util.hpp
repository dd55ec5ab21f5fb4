#pragma once
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/compensator/robot.hpp"
#include "pa10/drivers/pa10_driver.hpp"  // kNumJoints, Vector7d: the PA10's sizes

#include <random>
#include <string>

namespace pa10::test {

inline std::string source_path(const std::string& rel) { return std::string(PA10_SOURCE_DIR) + "/" + rel; }
/// The PA10-7C's chain as the paper lays it out: 7 revolute standard-DH joints, periods 1 and 2,
/// compliance of joints 2 and 4: the paper's 37 / 68 parameters in the paper's order (the core
/// has no default arm; the tests' reference chain is this one).
inline ChainStructure pa10_chain() {
  std::array<JointStructure, kMaxJoints> j{};
  return ChainStructure(kNumJoints, j, ChainStructure::compliance_terms({1, 3}));
}
/// The PA10-7C's chain with every parameter 0.
inline KinematicModel pa10_model() { return KinematicModel(pa10_chain(), ParamVector::Zero(pa10_chain().size())); }
inline RobotDescription pa10_robot() { return io::load_robot_yaml(source_path("robots/pa10-7c.yaml")); }
inline RobotDescription motoman_robot() {
  return io::load_robot_yaml(source_path("robots/motoman-left.yaml"));
}

inline JointVector random_joints(const RobotDescription& r, std::mt19937& rng) {
  JointVector q(r.joint_count());
  for (int j = 0; j < r.joint_count(); ++j) {
    std::uniform_real_distribution<double> u(r.joints[j].lower_rad, r.joints[j].upper_rad);
    q[j] = u(rng);
  }
  return q;
}

/// Parameters perturbed by random deviations (lengths ~ mm, angles ~ mrad, non-geometric ~ mrad),
/// so that tests never run only on the special case of the nominal values.
inline ParamVector perturbed(const ParamVector& p, std::mt19937& rng, bool nongeometric,
                             const ChainStructure& s = pa10_chain()) {
  std::normal_distribution<double> n(0.0, 1.0);
  ParamVector out = p;
  for (int i = 0; i < s.size(); ++i) {
    if (i >= s.geometric_size() && !nongeometric) continue;
    out[i] += (i < s.geometric_size() ? 2e-3 : 1e-3) * n(rng);
  }
  return out;
}

/// The nominal PA10-7C with its limits and base pose, and the joints of the teaching grid.
struct NominalPa10 {
  RobotDescription r = pa10_robot();
  KinematicModel m = r.nominal_model();
  JointLimits lim{r.lower_limits(), r.upper_limits()};
  Eigen::Isometry3d T = calib::tracker_from_base(r.nominal_parameters());
  std::vector<JointVector> grid_q() const {
    std::vector<JointVector> q;
    for (const auto& p : calib::paper_grid_base()) {
      q.push_back(solve_position_ik(m, lim, T * p, r.reference_posture_rad, r.reference_posture_rad).q_rad);
    }
    return q;
  }
};

}  // namespace pa10::test
