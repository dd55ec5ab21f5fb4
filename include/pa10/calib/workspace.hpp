#pragma once
/// @file workspace.hpp
/// The point sets an arm works on, in the robot base frame [m], and frame conversions. Every
/// set is laid in the arm's working box (RobotDescription::workspace); the paper's sets are
/// those of the PA10's box, kPaperWorkspace.
#include "pa10/compensator/kinematics.hpp"
#include "pa10/compensator/robot.hpp"

#include <cstdint>
#include <vector>

namespace pa10::calib {

/// The paper's teaching volume: x 300..700, y -100..300, z 450..750 mm (base).
inline const RobotDescription::Box kPaperWorkspace{Vector3d(0.3, -0.1, 0.45), Vector3d(0.7, 0.3, 0.75)};

/// Teaching grid: 5 x 5 x 4 points spanning the box (the paper's: 100 mm apart).
std::vector<Vector3d> teaching_grid_base(const RobotDescription::Box& box);
/// Circle of radius r in a horizontal plane around `centre` (base frame), n points.
std::vector<Vector3d> circle_base(const Vector3d& centre_m, double radius_m, int n);
/// Trial circles in the box, 100 points: trials 1 and 2 around the box's centre, radius a
/// quarter of its smaller horizontal extent; trial 3 a third of the box's height higher (the
/// paper's: centre (500, 100, 600) mm, r = 100 mm; trial 3 at z = 700 mm).
std::vector<Vector3d> trial_circle_base(const RobotDescription::Box& box, int trial);
/// The paper's sets (kPaperWorkspace).
std::vector<Vector3d> paper_grid_base();
std::vector<Vector3d> trial_circle_base(int trial);

/// The arm's working box: the description's `workspace` when it has one. Else a box centred on
/// the reflector at the reference posture, 0.4 x 0.4 x 0.3 of the arm's reach (the distance
/// from its first axis to that reflector), shrunk until the nominal IK from the reference
/// posture reaches the teaching grid, the trial circles and the ISO 9283 cube. Throws
/// pa10::Error naming the arm when no box down to 1/20 of that size is reachable.
RobotDescription::Box working_box(const RobotDescription& robot);
/// A working posture and box chosen for an arm whose description gives neither (a URDF).
struct PostureChoice {
  JointVector posture_rad;      ///< inside the limits, away from singularities
  RobotDescription::Box box;    ///< base frame [m], a cube centred on the reflector at the posture
  double conditioning = 0;      ///< position_conditioning at the posture
  int candidates = 0;           ///< postures whose working box was searched
};
/// Choose the reference posture and working box for `robot` (its own ones ignored): of `samples`
/// postures drawn uniformly inside the limits (continuous joints within +-pi; seeded), those
/// with the reflector above the base plane (z > 0 in the base frame), between 35 % and 80 % of
/// the arm's reach from the first axis, a well-conditioned position Jacobian and every joint
/// away from its limits are ranked; for the best `candidates` the largest cube (from 0.6 of the
/// reach down by 15 % steps, then refined by halving) whose teaching grid, trial circles and ISO 9283 cube the nominal IK
/// from that posture reaches, with its floor 5 % of the reach above the base plane, is found; the largest cube
/// wins. Throws pa10::Error naming the arm when none is reachable.
PostureChoice choose_working_posture(const RobotDescription& robot, std::uint64_t seed = 1, int samples = 2000, int candidates = 24);

/// The nominal IK from the reference posture reaches every one of `points` (base frame).
bool reachable(const RobotDescription& robot, const std::vector<Vector3d>& points_base);

/// Base pose part of a parameter vector as an isometry T_tracker_base.
Eigen::Isometry3d tracker_from_base(const ParamVector& p);
std::vector<Vector3d> transform(const Eigen::Isometry3d& T, const std::vector<Vector3d>& pts);

}  // namespace pa10::calib
