#pragma once
/// @file robot.hpp
/// A serial-arm description: N joints (1..kMaxJoints), each revolute or prismatic or locked, in
/// its own convention (parameters.hpp), with its limits and non-geometric terms (frames and
/// units: frames.hpp; the YAML: docs/robot-description.md).
#include "pa10/compensator/kinematics.hpp"
#include "pa10/compensator/parameters.hpp"

#include <Eigen/Geometry>

#include <array>
#include <string>
#include <optional>
#include <vector>

namespace pa10 {

struct JointDescription {
  std::string name;
  JointType type = JointType::kRevolute;
  Convention convention = Convention::kStandardDh;
  double theta_offset_rad = 0.0;  ///< DH forms: added to q_i inside Rz
  double d_m = 0.0;
  double a_m = 0.0;
  double alpha_rad = 0.0;
  double beta_rad = 0.0;          ///< Hayati: rotation about y after Rx(alpha)
  /// Placement convention: the joint origin in the previous frame, x y z [m] roll pitch yaw [rad].
  std::array<double, 6> placement{};
  Vector3d axis = Vector3d::UnitZ();  ///< placement convention: motion axis (unit)
  double lower_rad = 0.0;  ///< joint limit, lower < upper [rad, or m for a prismatic joint]
  double upper_rad = 0.0;
  double gear_ratio = 1.0;  ///< reduction ratio motor:joint (> 0); used by the digital twin
  bool locked = false;      ///< an external axis held still through a campaign
  double locked_value = 0.0;
  /// Transmission sinusoids (cycles per joint turn), default one and two per turn.
  std::vector<double> periods{1.0, 2.0};
  /// Axis wobble: harmonics of the joint's 6-DoF placement over its own angle (parameters.hpp),
  /// 0 (default) = none; a driven revolute joint only, at most kMaxWobble.
  int wobble = 0;
  double gravity_offset_rad = 0.0;  ///< phi of the compliance terms (parameters.hpp)
  /// The link after this joint: mass [kg] and centre of mass in its frame [m] (where given, the
  /// compliance is driven by the gravity torque of the links, parameters.hpp).
  double mass_kg = 0.0;
  Vector3d com_m = Vector3d::Zero();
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
  std::vector<JointDescription> joints;
  /// Joints (0-based, increasing) with gravity compliance (parameters.hpp gives the terms).
  std::vector<int> compliance;
  /// Nominal pose of the base in the tracker frame: x, y, z [m], roll, pitch, yaw [rad].
  std::array<double, 6> base_in_tracker{};
  Vector3d reflector_in_flange_m = Vector3d::Zero();
  /// Joint angles a user would call the natural working posture (IK reference), [rad].
  JointVector reference_posture_rad;
  GeometricTolerances tolerances;
  /// Where the arm works: a box in the base frame [m] (YAML `workspace`). The demo's teaching
  /// grid and trial circles and the ISO 9283 cube are laid in it (calib/workspace.hpp); without
  /// one, calib::working_box finds a reachable box around the reference posture.
  struct Box {
    Vector3d lo_m = Vector3d::Zero(), hi_m = Vector3d::Zero();
  };
  std::optional<Box> workspace;
  /// Which driver moves this arm (YAML `driver`): `pa10-can` (the PA10's servo controller over
  /// CAN, drivers::Pa10Arm), or empty (`none`: no driver here; the user's own controller moves
  /// it, and the embedded default simulates it). Never inferred from the joint count.
  std::string driver;
  /// The description names the PA10's CAN driver (`driver: pa10-can`).
  bool pa10_can() const { return driver == "pa10-can"; }
  /// Gravity in the base frame [m/s^2] (YAML `gravity`; a wall- or ceiling-mounted arm).
  Vector3d gravity_base = Vector3d(0, 0, -9.81);
  /// Some link has a mass: compliance is the torque form.
  bool has_masses() const {
    for (const auto& j : joints) {
      if (j.mass_kg > 0) return true;
    }
    return false;
  }

  int joint_count() const { return static_cast<int>(joints.size()); }
  /// The chain structure (throws std::invalid_argument naming the joint if it is not one).
  ChainStructure structure() const;
  /// The parameter vector of this description: geometric entries from it, non-geometric 0.
  ParamVector nominal_parameters() const;
  /// The nominal model: structure() with nominal_parameters().
  KinematicModel nominal_model() const { return KinematicModel(structure(), nominal_parameters()); }
  JointVector lower_limits() const;
  JointVector upper_limits() const;
  /// The reference posture, or zeros (locked joints at their value) when none is given.
  JointVector reference() const;

 private:
  ParamVector nominal_parameters_of(const ChainStructure& s) const;
};

/// How far the reflector's position Jacobian (3 x N, locked joints zeroed) at `q` is from losing
/// rank: sigma_3 / sigma_1, 0 at a singular posture (the arm stretched, the reflector on the
/// first axis), at most 1.
double position_conditioning(const KinematicModel& model, const JointVector& q);

/// Why `q` is not a working posture of `robot`, or empty when it is one: a joint outside its
/// limits (named, 1-based, with its value and range), or a posture where the reflector's
/// position Jacobian loses rank (position_conditioning below `min_conditioning`), naming the
/// joint whose motion alone removes the singularity and where to move it. The caller names the
/// posture (the flag, the file and field).
std::string posture_problem(const RobotDescription& robot, const JointVector& q, double min_conditioning = 1e-3);

/// x y z [m] roll pitch yaw [rad] of a rigid transform (R = Rz(yaw) Ry(pitch) Rx(roll)).
std::array<double, 6> xyz_rpy(const Eigen::Isometry3d& T);

/// The same arm with every joint in the placement convention (the URDF joint origin: 6 numbers
/// per joint, motion about the joint's own axis): the same FK for every posture (to rounding),
/// the most general geometric model of a serial chain; the identifiability analysis reduces it
/// to its identifiable base parameters. Limits, locks, periods and compliance are kept.
RobotDescription placement_form(const RobotDescription& robot);

}  // namespace pa10
