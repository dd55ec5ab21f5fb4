#pragma once
/// @file urdf.hpp
/// The calibrated geometric chain as a URDF (ROS, MoveIt, KDL): tracker frame as the root, the
/// calibrated tracker->base pose, one revolute joint per DH row and the reflector as a fixed
/// link (docs/calibration-file.md, "URDF"). What a URDF cannot hold — Method I's gear and
/// compliance terms, the learned network — is left out and said so in the file's comment.
#include "pa10/calib/io_types.hpp"

#include <string>

namespace pa10::calib {

struct UrdfOptions {
  std::string robot_name;        ///< empty: the calibration's robot name
  double velocity_rad_s = 1.0;   ///< URDF needs a velocity limit; the robot description has none
  double effort_nm = 0.0;        ///< likewise an effort limit (0: not given)
};

/// The URDF text. Links: tracker -> base_link -> joint_i_link (after the rotation of joint i) ->
/// frame_i (standard DH frame i) ... frame_7 (flange) -> reflector. Joint i's origin is the
/// calibrated theta offset (Rz); the fixed joint dh_i after it is Tz(d) Tx(a) Rx(alpha), so every
/// origin is exact (no Euler conversion). Lengths in m, angles in rad.
std::string export_urdf(const Calibration& c, const UrdfOptions& o = {});

}  // namespace pa10::calib
