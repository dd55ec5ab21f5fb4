#pragma once
/// @file input_checks.hpp
/// What a calibration's inputs can get wrong before any fitting: the measured positions in the
/// wrong unit (metres under `x_mm`), joint values outside the limits (degrees under `q*_rad`),
/// a reflector on the last joint's axis (that joint's angle moves nothing the tracker sees).
/// `pa10cal calibrate` stops on each (a warning with `--force`).
#include "pa10/compensator/robot.hpp"
#include "pa10/io/csv.hpp"

#include <optional>
#include <string>
#include <vector>

namespace pa10::calib {

struct InputCheckOptions {
  /// The registration's best scale (Umeyama with scale, nominal model onto the measured points)
  /// outside [1 / max_scale_ratio, max_scale_ratio] is a unit mistake. A real arm's geometry is
  /// within 1e-3 of its nominal scale.
  double max_scale_ratio = 1.1;
  /// How far beyond its limits a measured joint value may lie (a controller reports a little past
  /// a soft limit) [rad, m for a prismatic joint], and as a share of the joint's range.
  double limit_tolerance_rad = 0.05, limit_tolerance_share = 0.02;
  /// The reflector closer than this to the last driven revolute joint's axis [m].
  double min_reflector_offset_m = 1e-3;
};

struct InputProblem {
  std::string column;   ///< the columns it is about ("x_mm,y_mm,z_mm", "q3_rad"), or the description's field
  std::string message;  ///< what is wrong and what to do, without the file's name
};

/// The last driven joint, where it is revolute: its index, the reflector's distance from its axis
/// at the reference posture [m] (0: its angle moves nothing the tracker sees) and the axis in the
/// flange frame.
struct LastAxis {
  int joint = -1;
  double reflector_distance_m = 0;
  Vector3d axis_in_flange = Vector3d::UnitZ();
};
std::optional<LastAxis> last_axis_of(const RobotDescription& robot);

/// The reflector moved `offset_m` off the last joint's axis (`axis`, last_axis_of(robot)),
/// perpendicular to it along the flange axis most perpendicular to it (the flange frame) [m]:
/// where a campaign can calibrate that joint.
Vector3d reflector_off_axis(const RobotDescription& robot, const LastAxis& axis, double offset_m);

/// Every problem found in `m` against `robot` (empty: none). Rows of further reflectors (smr > 0)
/// are left out of the scale check (their offsets are unknown before the fit).
std::vector<InputProblem> check_inputs(const RobotDescription& robot, const std::vector<io::Measurement>& m,
                                       const InputCheckOptions& o = {});

}  // namespace pa10::calib
