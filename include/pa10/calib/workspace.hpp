#pragma once
/// @file workspace.hpp
/// The paper's point sets, in the robot base frame [m], and frame conversions.
#include "pa10/compensator/kinematics.hpp"

#include <vector>

namespace pa10::calib {

/// Teaching grid: 5 x 5 x 4 points 100 mm apart, x 300..700, y -100..300, z 450..750 mm (base).
std::vector<Vector3d> paper_grid_base();
/// Circle of radius r in a horizontal plane around `centre` (base frame), n points.
std::vector<Vector3d> circle_base(const Vector3d& centre_m, double radius_m, int n);
/// Trial 1/2 circle: centre (500, 100, 600) mm, r = 100 mm, 100 points. Trial 3: z = 700 mm.
std::vector<Vector3d> trial_circle_base(int trial);

/// Base pose part of a parameter vector as an isometry T_tracker_base.
Eigen::Isometry3d tracker_from_base(const ParamVector& p);
std::vector<Vector3d> transform(const Eigen::Isometry3d& T, const std::vector<Vector3d>& pts);

}  // namespace pa10::calib
