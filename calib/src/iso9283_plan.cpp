// ISO 9283: making a plan (the joints by the nominal IK or the compensator).
#include "pa10/calib/iso9283.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/workspace.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/compensator/kinematics.hpp"

#include <cstdio>
#include <string>

namespace pa10::calib::iso9283 {
namespace {
std::string mm3(const Vector3d& p) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.1f, %.1f, %.1f) mm", p.x() * 1e3, p.y() * 1e3, p.z() * 1e3);
  return b;
}
}  // namespace

std::vector<PlanRow> make_plan(const PlanOptions& s) {
  if (s.cycles < 2) throw Error("iso9283 plan: at least 2 cycles are needed (the standard asks for 30)");
  if (!(s.cube.side_m > 0.0)) throw Error("iso9283 plan: the cube's side must be positive");
  const auto poses = test_poses(s.cube);
  const Eigen::Isometry3d T = tracker_from_base(s.registration);
  std::array<Vector3d, 5> target;
  for (int k = 0; k < 5; ++k) target[k] = T * poses[k];
  std::array<JointVector, 5> q;
  if (s.compensator) {
    const auto c = correct_targets(*s.compensator, {target.begin(), target.end()});
    for (int k = 0; k < 5; ++k) {
      if (c[k].status != CorrectionStatus::kOk) {
        throw Error("iso9283 plan: P" + std::to_string(k + 1) + " " + mm3(poses[k]) + " (base frame): the compensator refused it (" +
                    std::string(to_string(c[k].status)) + "); choose a smaller --cube-side or another --cube-center");
      }
      q[k] = c[k].q_rad;
    }
  } else {
    const KinematicModel nominal(s.robot.structure(), s.registration);
    const JointLimits lim{s.robot.lower_limits(), s.robot.upper_limits()};
    for (int k = 0; k < 5; ++k) {
      const auto ik = solve_position_ik(nominal, lim, target[k], s.robot.reference(), s.robot.reference());
      if (ik.status != IkStatus::kConverged) {
        throw Error("iso9283 plan: P" + std::to_string(k + 1) + " " + mm3(poses[k]) +
                    " (base frame) is unreachable by the nominal IK; choose a smaller --cube-side or another --cube-center");
      }
      q[k] = ik.q_rad;
    }
  }
  std::vector<PlanRow> plan;
  for (int c = 1; c <= s.cycles; ++c) {
    for (int pose : kCycleOrder) {
      plan.push_back({static_cast<int>(plan.size()), c, pose, poses[pose - 1], target[pose - 1], q[pose - 1]});
    }
  }
  return plan;
}

}  // namespace pa10::calib::iso9283
