#pragma once
/// @file frames.hpp
/// The frames and units of pa10cal, defined once; every other header refers here.
///
/// Units: SI everywhere inside the code (metre, radian, second). Files name their units in
/// their column names (`q1_rad`, `x_mm`); conversion happens only at the file boundary.
///
/// Frames (right-handed):
///  - **tracker** (`T`): the laser tracker's own measurement frame. It is the *world* frame of
///    pa10cal: measurements, targets handed to `correct`, and the output of FK are expressed in it.
///  - **base** (`B`): the robot base, DH frame 0. Its z axis is joint 1's axis. Its pose in the
///    tracker frame, `T_tracker_base`, is part of the parameter vector (x, y, z in m; roll, pitch,
///    yaw in rad, composed as `R = Rz(yaw) * Ry(pitch) * Rx(roll)`, then translated).
///  - **link i** (`Li`, i = 1..7): the standard Denavit-Hartenberg frame after joint i,
///    `T_{i-1,i} = Rz(q_i + theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i)`.
///  - **flange** (`F`): link frame 7, the last DH frame.
///  - **reflector** (`R`): the centre of the tracker's reflector (SMR). Only its position matters:
///    `reflector_in_flange_m` is its offset in the flange frame.
///
/// Transforms are named `T_to_from`: `T_tracker_base` maps base coordinates into the tracker frame.
/// The tip position `p_tracker = T_tracker_base * T_base_flange(q) * reflector_in_flange`.
