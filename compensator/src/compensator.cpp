#include "pa10/compensator/compensator.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace pa10 {

std::string_view to_string(CorrectionStatus s) {
  switch (s) {
    case CorrectionStatus::kOk: return "ok";
    case CorrectionStatus::kIterationLimit: return "iteration-limit";
    case CorrectionStatus::kUnreachable: return "unreachable";
    case CorrectionStatus::kInputInvalid: return "input-invalid";
    case CorrectionStatus::kOutputClamped: return "output-clamped";
    case CorrectionStatus::kCorrectionTooLarge: return "correction-too-large";
  }
  return "unknown";
}

std::string_view to_string(Coverage c) {
  switch (c) {
    case Coverage::kUnknown: return "unknown";
    case Coverage::kInside: return "inside";
    case Coverage::kOutside: return "outside";
  }
  return "unknown";
}

bool CompensatorParams::finalize(std::string* why) {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!model.parameters().allFinite()) return fail("calibrated parameters not finite");
  const int n = model.joints();
  if (nominal.structure() != model.structure()) return fail("the nominal and calibrated models are different chains");
  if (limits.lower_rad.size() != n || limits.upper_rad.size() != n || reference.size() != n) {
    return fail("joint limits or reference posture of another joint count than the model");
  }
  if (input == NetworkInput::kJoints && (net_joints.in_mean.size() != n || net_joints.outputs() != n)) {
    return fail("joint network of another joint count than the model");
  }
  if (input == NetworkInput::kPosition && net_position.outputs() != n) return fail("network of another joint count than the model");
  if (!residual.empty() && residual.inputs.joints != n) return fail("residual model of another joint count than the model");
  if (!limits.lower_rad.allFinite() || !limits.upper_rad.allFinite() ||
      (limits.lower_rad.array() >= limits.upper_rad.array()).any()) {
    return fail("joint limits not finite or reversed");
  }
  if (!reference.allFinite() || !limits.contains(reference)) {
    return fail("reference posture not finite or outside the joint limits");
  }
  if (input == NetworkInput::kPosition && !net_position.all_finite()) return fail("network weights not finite");
  if (input == NetworkInput::kJoints && !net_joints.all_finite()) return fail("network weights not finite");
  if (!(settings.max_correction_rad > 0) || !(settings.max_step_rad > 0) ||
      settings.ik.max_iterations < 1 || settings.ik.max_iterations > 1000 ||
      settings.joint_fixed_point_iterations < 1 || settings.joint_fixed_point_iterations > 20 ||
      settings.residual_iterations_cold < 1 || settings.residual_iterations_cold > 20 ||
      settings.residual_iterations_warm < 1 || settings.residual_iterations_warm > 20 ||
      !(settings.max_residual_m > 0) || settings.posture_ik.max_iterations < 1 ||
      settings.posture_ik.max_iterations > 1000) {
    return fail("compensator settings out of range");
  }
  if (!residual.empty() && (!residual.z.allFinite() || !residual.alpha.allFinite() ||
                            !residual.inverse_length.allFinite() || !std::isfinite(residual.coverage_radius))) {
    return fail("residual model not finite");
  }
  reach = reach_bound(model, limits);
  nominal_reach = reach_bound(nominal, limits);
  return true;
}

namespace {
JointVector fallback(const CompensatorParams& p, const CompensatorWorkspace& w) {
  return w.have_sent ? w.q_sent : p.reference;
}
CorrectionStatus refuse(const CompensatorParams& p, const CompensatorWorkspace& w, CorrectionStatus s,
                        JointVector& q_out) {
  q_out = fallback(p, w);
  return s;
}
}  // namespace

namespace {

/// How the calibrated IK resolves the redundancy of a position target.
enum class Keep {
  kFamily,   ///< the nominal IK's posture family: the posture it takes for some target (a Cartesian target)
  kPosture,  ///< the smallest step from q_posture (a taught joint target: its own posture)
};

/// The shared body: q_posture is the posture to start from (nominal IK of the target, or the
/// taught joints); the command reaches the target on the calibrated model with its residual, in
/// the posture `keep` says, minus the network correction.
CorrectionStatus correct_from(const CompensatorParams& p, CompensatorWorkspace& w, const Vector3d& target,
                              const JointVector& q_posture, Keep keep, JointVector& q_out) noexcept {
  const CompensatorOptions& s = p.settings;
  const bool warm = w.warm;
  JointVector q = warm ? w.q_cal : q_posture;
  // A Cartesian target warm: the solve starts from the last two solutions extrapolated (the
  // target moves smoothly; the family's condition is met to first order only per step, since the
  // pull toward the reference is long, so a seed off by a cycle's motion would take a step more).
  JointVector seed = q;
  if (warm && keep == Keep::kFamily && w.have_cal_before) seed = 2.0 * w.q_cal - w.q_cal_before;
  // The family: the pull toward the reference on the nominal model's null space; a taught
  // posture: the pull toward it on the calibrated model's own.
  const JointVector& pull_toward = keep == Keep::kFamily ? p.reference : q_posture;
  const KinematicModel* family = keep == Keep::kFamily ? &p.nominal : nullptr;
  Vector3d r = Vector3d::Zero();
  double distance = 0.0;
  IkResult ik;
  const int passes = p.residual.has_mean ? (warm ? s.residual_iterations_warm : s.residual_iterations_cold) : 1;
  // The model's position at q: kept from the IK that found q (the last cycle's, warm) rather
  // than evaluated again.
  bool have_pq = warm && w.have_p_cal;
  Vector3d pq = w.p_cal;
  for (int i = 0; i < passes; ++i) {
    if (p.residual.has_mean) r = p.residual.evaluate(q, have_pq ? pq : p.model.position(q), &distance);
    ik = solve_position_ik(p.model, p.limits, target - r, seed, pull_toward, s.ik, p.reach, family);
    if (ik.status != IkStatus::kConverged) break;
    q = ik.q_rad;
    seed = q;
    have_pq = ik.has_position;
    pq = ik.position_m;
  }
  w.last_iterations = ik.iterations;
  if (ik.status != IkStatus::kConverged) {
    w.warm = false;  // next cycle starts cold: never chase a bad solution
    return refuse(p, w,
                  ik.status == IkStatus::kIterationLimit ? CorrectionStatus::kIterationLimit
                                                         : CorrectionStatus::kUnreachable,
                  q_out);
  }
  // Two consecutive solutions in the family: their extrapolation seeds the next one.
  w.have_cal_before = warm && keep == Keep::kFamily && w.cal_in_family;
  w.cal_in_family = keep == Keep::kFamily;
  if (w.have_cal_before) w.q_cal_before = w.q_cal;
  w.q_cal = ik.q_rad;
  w.have_p_cal = ik.has_position;
  w.p_cal = ik.position_m;
  w.warm = true;
  w.last_residual_m = r;
  if (!r.allFinite() || r.norm() > s.max_residual_m) {
    w.warm = false;
    return refuse(p, w, CorrectionStatus::kCorrectionTooLarge, q_out);
  }
  JointVector dq = JointVector::Zero(p.model.joints());
  if (p.input == NetworkInput::kPosition) {
    dq = p.net_position.evaluate(target);
  } else if (p.input == NetworkInput::kJoints) {
    // q = q_cal - dq(q): a contraction for small corrections; fixed iteration count.
    for (int i = 0; i < s.joint_fixed_point_iterations; ++i) dq = p.net_joints.evaluate(ik.q_rad - dq);
  }
  w.last_correction = dq;
  if (!dq.allFinite() || dq.cwiseAbs().maxCoeff() > s.max_correction_rad) {
    return refuse(p, w, CorrectionStatus::kCorrectionTooLarge, q_out);
  }
  const JointVector qc = ik.q_rad - dq;
  if (!p.limits.contains(qc)) {
    return refuse(p, w, CorrectionStatus::kOutputClamped, q_out);
  }
  if (w.have_sent && std::isfinite(s.max_step_rad) && (qc - w.q_sent).cwiseAbs().maxCoeff() > s.max_step_rad) {
    return refuse(p, w, CorrectionStatus::kOutputClamped, q_out);
  }
  // Coverage of the command's posture (the residual model's distances; the data region's when
  // the calibration has no residual model).
  if (p.residual.empty()) {
    w.coverage = Coverage::kUnknown;
  } else {
    if (!p.residual.has_mean) p.residual.evaluate(qc, Vector3d::Zero(), &distance);
    w.last_distance = distance;
    w.coverage = p.residual.covers(distance) ? Coverage::kInside : Coverage::kOutside;
  }
  q_out = qc;
  w.q_sent = qc;
  w.have_sent = true;
  return CorrectionStatus::kOk;
}

}  // namespace

CorrectionStatus correct(const CompensatorParams& p, CompensatorWorkspace& w, const Vector3d& target,
                         JointVector& q_out) noexcept {
  const CompensatorOptions& s = p.settings;
  if (!target.allFinite()) return refuse(p, w, CorrectionStatus::kInputInvalid, q_out);
  if ((target - p.reach.shoulder_m).norm() > s.workspace_margin * p.reach.bound_m) {
    return refuse(p, w, CorrectionStatus::kUnreachable, q_out);
  }
  // Warm (the target moved a little since the last cycle): the calibrated solve starts from the
  // last command's posture (in the family when it was a Cartesian target's) and needs no nominal
  // posture. Cold: it starts from the posture the uncorrected arm takes for this target,
  // q_nom = IK_nominal(target), in the calibration's posture family.
  if (w.warm) return correct_from(p, w, target, w.q_cal, Keep::kFamily, q_out);
  const IkResult posture = solve_position_ik(p.nominal, p.limits, target, p.reference, p.reference, s.posture_ik, p.nominal_reach);
  if (posture.status != IkStatus::kConverged) {
    w.warm = false;
    return refuse(p, w,
                  posture.status == IkStatus::kIterationLimit ? CorrectionStatus::kIterationLimit
                                                              : CorrectionStatus::kUnreachable,
                  q_out);
  }
  return correct_from(p, w, target, posture.q_rad, Keep::kFamily, q_out);
}

CorrectionStatus correct_joint_target(const CompensatorParams& p, CompensatorWorkspace& w,
                                      const JointVector& q_nominal, JointVector& q_out) noexcept {
  if (q_nominal.size() != p.model.joints() || !q_nominal.allFinite()) return refuse(p, w, CorrectionStatus::kInputInvalid, q_out);
  if (!p.limits.contains(q_nominal)) {
    return refuse(p, w, CorrectionStatus::kInputInvalid, q_out);
  }
  return correct_from(p, w, p.nominal.position(q_nominal), q_nominal, Keep::kPosture, q_out);
}

}  // namespace pa10
