#pragma once
/// @file robot.hpp
/// A 7-revolute standard-DH robot description (frames and units: frames.hpp).
#include "pa10/compensator/parameters.hpp"

#include <array>
#include <string>

namespace pa10 {

struct JointDescription {
  double theta_offset_rad = 0.0;  ///< added to q_i inside Rz
  double d_m = 0.0;
  double a_m = 0.0;
  double alpha_rad = 0.0;
  double lower_rad = 0.0;  ///< joint limit, lower < upper
  double upper_rad = 0.0;
  double gear_ratio = 1.0;  ///< reduction ratio motor:joint (> 0); used by the digital twin
};

/// Manufacturing tolerances of the geometric parameters (1 sigma) and the size of what the
/// geometric model cannot explain (noise, repeatability, non-geometric errors; per coordinate,
/// 1 sigma): the prior and the noise model of a geometric calibration (docs/robot-description.md,
/// docs/calibration.md). All 0 (absent): an unregularised fit.
struct GeometricTolerances {
  double dh_length_m = 0, dh_angle_rad = 0;      ///< every d, a / theta, alpha
  double base_length_m = 0, base_angle_rad = 0;  ///< the base pose after the rigid registration
  double reflector_m = 0;                        ///< the reflector offset
  double unmodelled_m = 0;
  /// The unmodelled error as a smooth field (optional; 0: independent per pose): the correlation
  /// of two poses' unmodelled errors is (1 - nugget) exp(-d^2 / (2 length^2)) for tip positions
  /// d apart (calib::fit_unmodelled_field estimates both from a calibration's residuals).
  double unmodelled_length_m = 0, unmodelled_nugget = 0;
  bool present() const { return unmodelled_m > 0; }
};

struct RobotDescription {
  std::string name;
  std::array<JointDescription, kNumJoints> joints{};
  /// Nominal pose of the base in the tracker frame: x, y, z [m], roll, pitch, yaw [rad].
  std::array<double, 6> base_in_tracker{};
  Vector3d reflector_in_flange_m = Vector3d::Zero();
  /// Joint angles a user would call the natural working posture (IK reference), [rad].
  Vector7d reference_posture_rad = Vector7d::Zero();
  GeometricTolerances tolerances;

  /// The 68-vector of this description: geometric entries from the description, non-geometric 0.
  ParamVector nominal_parameters() const;
  Vector7d lower_limits() const;
  Vector7d upper_limits() const;
};

}  // namespace pa10
