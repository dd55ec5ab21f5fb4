#pragma once
/// @file compensator.hpp
/// The per-cycle correction (paper Fig. 7): target X_r (tracker frame) -> the command that puts
/// the calibrated model (with its residual model r(q), when there is one) on the target, IK_cal(X_r - r),
/// in the nominal IK's posture family: the posture the nominal IK toward the reference posture
/// takes for some target (the postures a campaign planned by that IK was measured in, where the
/// learned models are known), not the calibrated model's own closest posture to the reference,
/// which leaves that family by about the correction times the distance to the reference (ik.hpp,
/// `family`) -> minus the network correction dq(X_r), when there is one: q = IK_cal - dq. (The
/// network was trained so that the real arm at command q reaches model(q + dq).) A cold call
/// starts from q_nom = IK_nominal(X_r), a warm one from the last two commands extrapolated. For
/// a taught joint target the command is the smallest step from the taught posture itself.
///
/// Parameters (read-only, validated once) are separate from the workspace (fixed-size state
/// carried between cycles). `correct()` never throws, never allocates, and runs a bounded
/// number of operations: at most `ik.max_iterations` IK iterations, and for the joint-input
/// network `joint_fixed_point_iterations` network evaluations.
#include "pa10/compensator/names.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/compensator/mlp.hpp"
#include "pa10/compensator/residual.hpp"

#include <string_view>

namespace pa10 {

enum class NetworkInput : int { kNone = 0, kPosition = 1, kJoints = 2 };
/// The names of a network's inputs (a calibration file's `network.input`, the options'):
/// position (x, y, z in the tracker frame, the paper's) | joints.
inline const EnumNames<NetworkInput>& network_input_names() {
  static const EnumNames<NetworkInput> names{"network input", {{"position", NetworkInput::kPosition}, {"joints", NetworkInput::kJoints}}};
  return names;
}
inline std::string to_string(NetworkInput i) { return network_input_names().name(i); }

enum class CorrectionStatus : int {
  kOk = 0,
  kIterationLimit,      ///< IK did not converge within its cap: refused
  kUnreachable,         ///< target outside the workspace or IK says unreachable: refused
  kInputInvalid,        ///< non-finite target: refused
  kOutputClamped,       ///< the corrected command broke a joint limit or the step limit: refused
  kCorrectionTooLarge,  ///< network correction above max_correction_rad, or residual above
                        ///< max_residual_m: refused
};
std::string_view to_string(CorrectionStatus s);

/// Where a corrected posture lies relative to the calibration data (ResidualField's distance
/// to the nearest calibration pose against its coverage radius). Not a refusal: outside the
/// data the correction is an extrapolation, and the caller decides (the loop counts and reports).
enum class Coverage : int { kUnknown = 0, kInside = 1, kOutside = 2 };
std::string_view to_string(Coverage c);

struct CompensatorOptions {
  /// IK to 0.1 um (the loop's requirement is < 1 um), null space settled to 1e-7 rad (the
  /// posture family's condition converges linearly: a solve from another seed lands within it).
  IkOptions ik{.max_iterations = 20,
                .tolerance_m = 1e-7,
                .step_tolerance_rad = 1e-7,
                .damping = 1e-4,
                .singular_threshold = 1e-2,
                .max_step_rad = 0.4,
                .nullspace_gain = 1.0};
  double max_correction_rad = 5e-3;   ///< largest network correction accepted (inf-norm)
  double max_step_rad = 0.02;         ///< largest change of the command per cycle (inf-norm);
                                      ///< infinity disables the check (offline use)
  int joint_fixed_point_iterations = 3;
  /// The posture IK on the nominal model: a cold call's start, q_nom = IK_nominal(X_r).
  IkOptions posture_ik = ik;
  /// Residual-model fixed point X_r - r(q): evaluations of r per call, from a cold start and
  /// warm (r at the previous cycle's posture, which moves by far less than r's length scales).
  int residual_iterations_cold = 3;
  int residual_iterations_warm = 1;
  double max_residual_m = 0.02;       ///< largest residual-model correction accepted
  double workspace_margin = 1.0;      ///< targets farther than margin * reach bound: unreachable
};

struct CompensatorParams {
  KinematicModel model;          ///< calibrated (geometric or Method I)
  KinematicModel nominal;        ///< nominal model (registered), for joint-space targets
  JointLimits limits;     ///< the arm's (its description's)
  JointVector reference;  ///< IK reference posture (posture family)
  NetworkInput input = NetworkInput::kNone;
  Mlp<3> net_position;
  Mlp<kJointInput> net_joints;
  /// The residual model (has_mean) or only the calibration data's region (coverage status);
  /// empty: no coverage information.
  ResidualField residual;
  CompensatorOptions settings;
  ReachBound reach;          ///< set by finalize(): the calibrated model's reach bound
  ReachBound nominal_reach;  ///< set by finalize(): the nominal model's (its cold posture solve)

  /// Derive the cached quantities and validate; returns false with a reason if invalid.
  bool finalize(std::string* why = nullptr);
};

struct CompensatorWorkspace {
  JointVector q_cal;   ///< previous IK solution on the calibrated model (warm start)
  JointVector q_cal_before;  ///< the one before it (when have_cal_before): a Cartesian target's
                             ///< warm solve starts from their extrapolation
  bool have_cal_before = false;
  bool cal_in_family = false;  ///< q_cal solved a Cartesian target (in the posture family)
  Vector3d p_cal = Vector3d::Zero();  ///< the calibrated model's position at q_cal (when have_p_cal)
  bool have_p_cal = false;
  JointVector q_sent;  ///< previous accepted command
  bool warm = false;
  bool have_sent = false;
  int last_iterations = 0;
  JointVector last_correction;
  Vector3d last_residual_m = Vector3d::Zero();  ///< residual-model correction of the last call
  double last_distance = 0.0;                   ///< to the calibration data [length scales]
  Coverage coverage = Coverage::kUnknown;       ///< of the last accepted command
  /// Forget the history (next call is a cold start from the reference posture).
  void reset() { warm = have_sent = false; }
};

/// Correct one Cartesian target. On kOk, q_out is the command to send. On any other status,
/// q_out is the safe fallback (the last accepted command, or the reference posture when there is
/// none), always finite and within limits; the caller must treat it as "hold", not as new.
CorrectionStatus correct(const CompensatorParams& p, CompensatorWorkspace& w, const Vector3d& target_m,
                         JointVector& q_out) noexcept;

/// Correct the nominal joint target of an offline-taught program: its target position is the
/// nominal model's FK of q_nominal, and the command is the smallest step from q_nominal (the
/// taught posture, chosen by the user for collisions, is kept); then as above.
CorrectionStatus correct_joint_target(const CompensatorParams& p, CompensatorWorkspace& w,
                                      const JointVector& q_nominal, JointVector& q_out) noexcept;

}  // namespace pa10
