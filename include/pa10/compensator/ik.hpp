#pragma once
/// @file ik.hpp
/// Position-only numerical IK for any chain (redundant with respect to the 3 position equations): damped least squares on the 3 position
/// equations with a full null-space step toward a reference posture. Each iteration solves
///     dq = J+ e + (I - J+ J) (q_ref - q),   J+ = J^T (J J^T + lambda^2 I)^-1,
/// i.e. the smallest change that removes the linearised error while moving toward q_ref.
/// Its fixed point is the posture closest to q_ref (Euclidean in joint space) that reaches the
/// target, so IK is a smooth, deterministic function of the target for a given q_ref.
/// Fixed-size, no allocation, no exceptions; the iteration count is capped.
#include "pa10/compensator/kinematics.hpp"

#include <string_view>

namespace pa10 {

enum class IkStatus : int {
  kConverged = 0,      ///< |error| <= tolerance, within joint limits
  kIterationLimit,     ///< not converged within max_iterations
  kUnreachable,        ///< target outside the reach of the arm (or stalled at a boundary)
  kLimitBound,         ///< not converged and a joint sits at a limit
  kInvalidInput,       ///< non-finite target, seed or reference
};
std::string_view to_string(IkStatus s);

struct IkOptions {
  int max_iterations = 60;
  double tolerance_m = 1e-10;       ///< position error to stop at (0.1 nm)
  double step_tolerance_rad = 1e-9; ///< and the step must be this small (null space settled)
  double damping = 1e-4;            ///< lambda at singularity [m]; vanishes when well conditioned
  double singular_threshold = 1e-2; ///< sigma_min [m] below which damping switches on
  double max_step_rad = 0.4;        ///< largest joint step per iteration (inf-norm)
  double nullspace_gain = 1.0;      ///< 1 = full step toward the reference posture
};

struct IkResult {
  IkStatus status = IkStatus::kInvalidInput;
  JointVector q_rad;
  double error_m = 0.0;
  int iterations = 0;
  /// The model's position at q_rad where the solver has it (converged on its last evaluation):
  /// a caller that needs it next (the compensator's residual model) need not evaluate it again.
  bool has_position = false;
  Vector3d position_m = Vector3d::Zero();
};

struct JointLimits {
  JointVector lower_rad;
  JointVector upper_rad;
  /// q within [lower, upper] in every joint (false for NaN or a size mismatch).
  bool contains(const JointVector& q) const noexcept {
    return q.size() == lower_rad.size() && (q.array() >= lower_rad.array()).all() && (q.array() <= upper_rad.array()).all();
  }
};

/// One iteration of the solver below from q: dq = J+ e + (I - J+ J) gain (q_ref - q), e the
/// position error (returned in *error_m, before the step; the position at q in *position_m).
/// No limits applied; locked joints do not move.
///
/// With a `family` (another model of the same joints, the nominal one), the pull toward q_ref
/// is taken along the family's null space, b = (I - Jf+ Jf) gain (q_ref - q), and the task along
/// the family's row space, a = Jf^T y with (J Jf^T) y = e - J b (an oblique step; both hold to
/// first order). The fixed point reaches the target on `model` in the posture the family's own
/// IK toward q_ref takes for some target (its stationarity: Jf's null space orthogonal to
/// q_ref - q), i.e. in the posture family of the postures that IK chose, rather than the closest
/// posture to q_ref on `model`. What a step leaves, the family's curvature over the step times
/// the pull, shrinks linearly: a long pull takes a step or two more than the plain solve.
JointVector ik_step(const KinematicModel& model, const Vector3d& target_m, const JointVector& q, const JointVector& reference,
                 const IkOptions& settings, double* error_m = nullptr, Vector3d* position_m = nullptr,
                 const KinematicModel* family = nullptr) noexcept;

/// Solve model.position(q) = target (tracker frame, m) starting from `seed`.
/// Joints are kept within `limits`. The seed is clamped into the limits first.
IkResult solve_position_ik(const KinematicModel& model, const JointLimits& limits,
                           const Vector3d& target_m, const JointVector& seed,
                           const JointVector& reference, const IkOptions& settings = {});

/// The reach bound below, for a caller that solves every cycle on one model and limits (the
/// compensator): computed once, not per solve.
struct ReachBound {
  Vector3d shoulder_m = Vector3d::Zero();
  double bound_m = 0.0;
};
/// The same solve with the model's reach bound given (it must be `model`'s within `limits`), and
/// optionally the posture family whose null space the pull toward `reference` uses (ik_step;
/// it must be a model of the same joints, else kInvalidInput).
IkResult solve_position_ik(const KinematicModel& model, const JointLimits& limits,
                           const Vector3d& target_m, const JointVector& seed,
                           const JointVector& reference, const IkOptions& settings, const ReachBound& reach,
                           const KinematicModel* family = nullptr);

/// A bound on the distance from a point on joint 1's axis (the shoulder) to any reachable tip
/// position [m] (prismatic travel from `limits`), used to declare far targets unreachable at once.
/// `limits` must fit the model (model.joints() finite bounds).
ReachBound reach_bound(const KinematicModel& model, const JointLimits& limits);

}  // namespace pa10
