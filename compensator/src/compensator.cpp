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

bool CompensatorParams::finalize(std::string* why) {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!model.parameters().allFinite()) return fail("calibrated parameters not finite");
  if (!limits.lower_rad.allFinite() || !limits.upper_rad.allFinite() ||
      (limits.lower_rad.array() >= limits.upper_rad.array()).any()) {
    return fail("joint limits not finite or reversed");
  }
  if (!reference.allFinite() || (reference.array() < limits.lower_rad.array()).any() ||
      (reference.array() > limits.upper_rad.array()).any()) {
    return fail("reference posture not finite or outside the joint limits");
  }
  if (input == NetworkInput::kPosition && !net_position.all_finite()) return fail("network weights not finite");
  if (input == NetworkInput::kJoints && !net_joints.all_finite()) return fail("network weights not finite");
  if (!(settings.max_correction_rad > 0) || !(settings.max_step_rad > 0) ||
      settings.ik.max_iterations < 1 || settings.ik.max_iterations > 1000 ||
      settings.joint_fixed_point_iterations < 1 || settings.joint_fixed_point_iterations > 20) {
    return fail("compensator settings out of range");
  }
  reach_m = reach_bound_m(model, shoulder_m);
  return true;
}

namespace {
Vector7d fallback(const CompensatorParams& p, const CompensatorWorkspace& w) {
  return w.have_sent ? w.q_sent : p.reference;
}
CorrectionStatus refuse(const CompensatorParams& p, const CompensatorWorkspace& w, CorrectionStatus s,
                        Vector7d& q_out) {
  q_out = fallback(p, w);
  return s;
}
}  // namespace

CorrectionStatus correct(const CompensatorParams& p, CompensatorWorkspace& w, const Vector3d& target,
                         Vector7d& q_out) noexcept {
  const CompensatorSettings& s = p.settings;
  if (!target.allFinite()) return refuse(p, w, CorrectionStatus::kInputInvalid, q_out);
  if ((target - p.shoulder_m).norm() > s.workspace_margin * p.reach_m) {
    return refuse(p, w, CorrectionStatus::kUnreachable, q_out);
  }
  const Vector7d seed = w.warm ? w.q_cal : p.reference;
  const IkResult ik = solve_position_ik(p.model, p.limits, target, seed, p.reference, s.ik);
  w.last_iterations = ik.iterations;
  if (ik.status != IkStatus::kConverged) {
    w.warm = false;  // next cycle starts cold: never chase a bad solution
    return refuse(p, w,
                  ik.status == IkStatus::kIterationLimit ? CorrectionStatus::kIterationLimit
                                                         : CorrectionStatus::kUnreachable,
                  q_out);
  }
  w.q_cal = ik.q_rad;
  w.warm = true;
  Vector7d dq = Vector7d::Zero();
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
  const Vector7d q = ik.q_rad - dq;
  if ((q.array() < p.limits.lower_rad.array()).any() || (q.array() > p.limits.upper_rad.array()).any()) {
    return refuse(p, w, CorrectionStatus::kOutputClamped, q_out);
  }
  if (w.have_sent && std::isfinite(s.max_step_rad) && (q - w.q_sent).cwiseAbs().maxCoeff() > s.max_step_rad) {
    return refuse(p, w, CorrectionStatus::kOutputClamped, q_out);
  }
  q_out = q;
  w.q_sent = q;
  w.have_sent = true;
  return CorrectionStatus::kOk;
}

CorrectionStatus correct_joint_target(const CompensatorParams& p, CompensatorWorkspace& w,
                                      const Vector7d& q_nominal, Vector7d& q_out) noexcept {
  if (!q_nominal.allFinite()) return refuse(p, w, CorrectionStatus::kInputInvalid, q_out);
  return correct(p, w, p.nominal.position(q_nominal), q_out);
}

}  // namespace pa10
