#pragma once
#include "pa10/calib/robot_io.hpp"
#include "pa10/compensator/robot.hpp"

#include <random>
#include <string>

namespace pa10::test {

inline std::string source_path(const std::string& rel) { return std::string(PA10_SOURCE_DIR) + "/" + rel; }
inline RobotDescription pa10_robot() { return calib::load_robot_yaml(source_path("robots/pa10-7c.yaml")); }
inline RobotDescription motoman_robot() {
  return calib::load_robot_yaml(source_path("robots/motoman-left.yaml"));
}

inline Vector7d random_joints(const RobotDescription& r, std::mt19937& rng) {
  Vector7d q;
  for (int j = 0; j < kNumJoints; ++j) {
    std::uniform_real_distribution<double> u(r.joints[j].lower_rad, r.joints[j].upper_rad);
    q[j] = u(rng);
  }
  return q;
}

/// Parameters perturbed by random deviations (lengths ~ mm, angles ~ mrad, non-geometric ~ mrad),
/// so that tests never run only on the special case of the nominal values.
inline ParamVector perturbed(const ParamVector& p, std::mt19937& rng, bool nongeometric) {
  std::normal_distribution<double> n(0.0, 1.0);
  ParamVector out = p;
  for (int i = 0; i < kNumParams; ++i) {
    if (i >= kNumGeometricParams && !nongeometric) continue;
    out[i] += (i < kNumGeometricParams ? 2e-3 : 1e-3) * n(rng);
  }
  return out;
}

}  // namespace pa10::test
