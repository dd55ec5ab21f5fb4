#pragma once
/// @file program_filter.hpp
/// The targets a vendor's controller must be given so that the real tool centre point reaches
/// the programmed ones (docs/program-filter.md). The controller moves the arm through its own
/// nominal kinematics: for a Cartesian target it solves the nominal IK, for a joint target it
/// goes to the joints. The filter finds the command q* at which the calibration predicts the real
/// TCP on the programmed pose, and gives the controller the nominal forward kinematics of q*
/// (a Cartesian target) or q* itself (a joint target).
///
/// Frames: poses are in the robot's **base frame** as its controller knows it (frames.hpp; the
/// controller's world when its user frame is the base), TCP poses as T_base_tcp =
/// T_base_flange(q) * T_flange_tcp. Where that frame is in the tracker: where the nominal model,
/// registered on the calibration's data (Calibration::nominal_registered), puts its base, the
/// frame in which a program taught or planned on the nominal arm is right on average. The
/// controller's kinematics is the nominal chain with its base at the identity.
#include "pa10/calib/pipeline.hpp"
#include "pa10/compensator/compensator.hpp"
#include "pa10/io/robot_program.hpp"

#include <Eigen/Geometry>

#include <memory>
#include <string_view>

namespace pa10::calib {

/// What became of one target.
enum class TargetStatus {
  kOk = 0,           ///< corrected, inside the calibration's data
  kOutsideData = 1,  ///< corrected, but the posture lies outside the calibration's data (an extrapolation)
  kUnreachable = 2,  ///< the nominal IK (the controller's) or the corrected solve did not reach the pose
  kOutsideLimits = 3,  ///< the corrected joints leave the joint limits
  kBeyondBound = 4,  ///< the correction is larger than the bound (PoseFilterOptions)
};
std::string_view to_string(TargetStatus s);
/// A status that leaves the target uncorrected (everything but kOk and kOutsideData).
inline bool refused(TargetStatus s) { return s != TargetStatus::kOk && s != TargetStatus::kOutsideData; }

struct PoseFilterOptions {
  double max_correction_m = 0.02;      ///< beyond: kBeyondBound (a correction this large is a wrong calibration or frame)
  double max_correction_rad = 0.05;
  double orientation_length_m = 0.1;   ///< weight of orientation against position in the pose solve [m/rad]
  int max_iterations = 100;
  double tolerance_m = 1e-10;          ///< position (and orientation x orientation_length_m) reached
};

struct FilteredTarget {
  TargetStatus status = TargetStatus::kUnreachable;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< the TCP pose to give the controller (base frame)
  JointVector q_rad;          ///< the corrected command
  JointVector q_nominal_rad;  ///< what the controller commands for the programmed target
  double correction_m = 0;    ///< |translation| of the given pose against the programmed one
  double correction_rad = 0;  ///< its rotation angle
  double sigma_m = 0;         ///< the calibration's predicted 1-sigma per axis at q (reflector)
  Coverage coverage = Coverage::kUnknown;
  std::string detail;         ///< why, for a refused target
};

/// The calibration's model of the real arm, and the controller's nominal one, for whole TCP poses.
class ProgramCorrector {
 public:
  /// `nominal_tool`: the tool file of a campaign with several reflectors or a probe (the nests'
  /// or the probe's nominal place on the flange, which the TCP is rigid with); for such a
  /// calibration, this or the one it kept (Calibration::nominal_tool; throws pa10::Error
  /// without either), ignored for one reflector.
  explicit ProgramCorrector(const Calibration& c, PoseFilterOptions o = {}, const io::Tool* nominal_tool = nullptr);
  ~ProgramCorrector();
  ProgramCorrector(const ProgramCorrector&) = delete;
  ProgramCorrector& operator=(const ProgramCorrector&) = delete;

  int joints() const;
  const std::vector<bool>& prismatic() const;  ///< per joint
  const std::vector<double>& held() const;     ///< per joint: a locked joint's value, NaN for a driven one
  const JointVector& reference() const;
  const JointLimits& limits() const;
  /// The controller's TCP pose at command q (nominal chain, base frame).
  Eigen::Isometry3d nominal_tcp(const JointVector& q, const Eigen::Isometry3d& T_flange_tcp) const;
  /// The real TCP pose the calibration predicts at command q (base frame). After a one-reflector
  /// campaign (positions of one point: the flange's orientation about it is not measured) the
  /// reflector where the calibration puts it (its chain, Method I, the network, the residual
  /// model), the tool's lever arm from the reflector as the nominal chain has it, and its
  /// orientation the nominal chain's, or with `flange_turn` (see flange_turn()) the calibrated
  /// flange's turned by it. After three reflectors or a 6-DoF probe (the orientation measured):
  /// the calibrated chain at the command's effective joints (Method I's deflection, the network's
  /// correction), the TCP moved with the tool that carries the nests (T_flange_tcp moved by the
  /// rigid motion that takes the nominal nests onto the calibrated ones, in the flange frame; a
  /// probe: its calibrated against its nominal orientation, about its centre; the calibrated
  /// flange's orientation is a gauge the nests' offsets trade with, their motion is not), the
  /// residual model's translation added (it is the reflector's: exact for a TCP near it);
  /// `flange_turn` is not used.
  Eigen::Isometry3d real_tcp(const JointVector& q, const Eigen::Isometry3d& T_flange_tcp, const Matrix3d* flange_turn = nullptr) const;
  /// One reflector: the turn G on the flange that takes the calibrated flange's orientation at
  /// command `from` onto the nominal chain's there. The calibrated flange is the true one up to a
  /// constant turn on the flange about the reflector (what positions cannot show), so
  /// real_tcp(q, tcp, &G)'s orientation turns from `from` to q as the calibrated chain does: at
  /// the command solved from the unfiltered q_nom the tool's true orientation is what it was at
  /// q_nom, the unfiltered program's.
  Matrix3d flange_turn(const JointVector& from) const;
  /// A Cartesian target: the controller's nominal IK from `seed` (its configuration), then the
  /// command nearest to it that puts the real TCP on the pose (6 joints: the whole pose; 7: the
  /// posture-keeping solution; fewer: the pose in least squares, position first).
  FilteredTarget pose_target(const Eigen::Isometry3d& T_base_tcp, const Eigen::Isometry3d& T_flange_tcp,
                             const JointVector& seed) const;
  /// A joint target: the pose the controller's nominal model gives it is what the program means;
  /// the command that puts the real TCP there, from the programmed joints.
  FilteredTarget joint_target(const JointVector& q_nominal, const Eigen::Isometry3d& T_flange_tcp) const;

 private:
  /// The joints the calibrated chain is at for command x (the network's correction).
  JointVector effective(const JointVector& x) const;
  /// The calibrated flange at effective joints qe (Method I's deflection), tracker frame.
  Eigen::Isometry3d calibrated_flange(const JointVector& qe) const;
  /// Solve pose(q) = T from seed q0, keeping close to q0; false if not reached.
  bool solve(bool real, const Eigen::Isometry3d& T, const Eigen::Isometry3d& T_flange_tcp, const JointVector& q0,
             JointVector& q, std::string* why) const;
  void finish(FilteredTarget& f, const Eigen::Isometry3d& programmed, const Eigen::Isometry3d& T_flange_tcp) const;
  struct Impl;
  std::unique_ptr<Impl> m_;
  PoseFilterOptions o_;
};

struct ProgramFilterOptions {
  Eigen::Isometry3d T_flange_tcp = Eigen::Isometry3d::Identity();  ///< the TCP where the program declares none (--tcp)
  /// The frame the program's targets are written in, in the base frame, where the program
  /// declares none (--frame: a user frame, a KRL base without its $config.dat).
  Eigen::Isometry3d T_base_frame = Eigen::Isometry3d::Identity();
  /// A target whose correction is below both stays as the file writes it (an identity
  /// calibration gives the file back byte for byte).
  double unchanged_below_m = 1e-9;
  double unchanged_below_rad = 1e-9;
  /// The arm's joints (0-based) the controller counts as external axes, in its order (RAPID's
  /// eax_a, KRL's E1; io::axis_map; empty: its default, the third joint of a seven-joint arm).
  std::vector<int> external_joints;
  /// INFORM's pulse positions: the pulses per degree (per mm) of each of the controller's axes,
  /// in its order (io::ArmAxes::pulses_per_unit; empty: a pulse position is refused).
  std::vector<double> pulses_per_unit;
};

/// One target of a program and what the filter made of it.
struct FilteredItem {
  io::ProgramItem item;
  FilteredTarget result;
  bool rewritten = false;  ///< its literal replaced in the output
};

struct ProgramFilterResult {
  std::vector<io::ProgramSource> files;  ///< the filtered program's files (refused targets as they were), as the program's
  const std::string& text() const { return files.at(0).text; }
  std::vector<FilteredItem> targets;  ///< in the order of execution (used_at)
  std::vector<io::ProgramGap> gaps;   ///< targets computed at run time, left as they are
  int refused = 0;                    ///< targets whose status is refused()
};

/// Filter a program: each target in the order it is moved to, a Cartesian one from the previous
/// target's configuration (or its own qnear, or the reference posture for the first), with the
/// TCP the program declares before it (else options.T_flange_tcp) and the frame it names (else
/// options.T_base_frame), the configuration its language's data name. Throws pa10::FileError
/// (file:line) for a joint list that does not hold the arm's joints (io::chain_joints), and for two tools (or
/// two frames) the program names without declaring them (one option cannot stand for both).
ProgramFilterResult filter_program(const io::RobotProgram& program, const ProgramCorrector& corrector,
                                   const ProgramFilterOptions& options = {});

}  // namespace pa10::calib
