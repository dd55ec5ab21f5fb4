#include "pa10/compensator/ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pa10 {

std::string_view to_string(IkStatus s) {
  switch (s) {
    case IkStatus::kConverged: return "converged";
    case IkStatus::kIterationLimit: return "iteration-limit";
    case IkStatus::kUnreachable: return "unreachable";
    case IkStatus::kLimitBound: return "limit-bound";
    case IkStatus::kInvalidInput: return "invalid-input";
  }
  return "unknown";
}

double reach_bound_m(const KinematicModel& model, Vector3d& shoulder_m) {
  const ParamVector& p = model.parameters();
  // Frame 1's origin is base + R_base (0, 0, d1) + a1 x1; joint 1 only spins the a1 term, so
  // measure from the point on the base z axis and add |a1| to the bound.
  const Matrix3d R = rpy_to_matrix<double>(p[param::kBaseRoll], p[param::kBasePitch],
                                           p[param::kBaseYaw]);
  shoulder_m = Vector3d(p[param::kBaseX], p[param::kBaseY], p[param::kBaseZ]) +
               R * Vector3d(0, 0, p[param::dh(0, param::kD)]);
  double bound = std::abs(p[param::dh(0, param::kA)]);
  for (int j = 1; j < kNumJoints; ++j) {
    bound += std::hypot(p[param::dh(j, param::kA)], p[param::dh(j, param::kD)]);
  }
  bound += p.segment<3>(param::kReflector).norm();
  return bound;
}

Vector7d ik_step(const KinematicModel& model, const Vector3d& target, const Vector7d& q, const Vector7d& qref,
                 const IkOptions& s, double* error_m) noexcept {
  Vector3d p;
  Jacobian3x7 J;
  model.position_and_jacobian(q, p, J);
  const Vector3d e = target - p;
  if (error_m) *error_m = e.norm();
  const Matrix3d JJt = J * J.transpose();
  // Damping only near a singularity. sigma_min^2 = lambda_min(J J^T) >= 4 det / trace^2
  // (since lambda_mid * lambda_max <= (trace / 2)^2): when that cheap bound clears the
  // threshold, no eigen-decomposition is needed.
  double lambda2 = 0.0;
  const double thr2 = s.singular_threshold * s.singular_threshold;
  const double tr = JJt.trace();
  if (4.0 * JJt.determinant() < thr2 * tr * tr) {
    Eigen::SelfAdjointEigenSolver<Matrix3d> eig;
    eig.computeDirect(JJt, Eigen::EigenvaluesOnly);
    const double smin2 = std::max(eig.eigenvalues()[0], 0.0);
    if (smin2 < thr2) lambda2 = s.damping * s.damping * (1.0 - smin2 / thr2);
  }
  const Eigen::LDLT<Matrix3d> ldlt(JJt + lambda2 * Matrix3d::Identity());
  const Vector7d dq_task = J.transpose() * ldlt.solve(e);
  const Vector7d v = s.nullspace_gain * (qref - q);
  const Vector7d dq_null = v - J.transpose() * ldlt.solve(J * v);
  return dq_task + dq_null;
}

IkResult solve_position_ik(const KinematicModel& model, const JointLimits& limits,
                           const Vector3d& target, const Vector7d& seed,
                           const Vector7d& reference, const IkOptions& s) {
  IkResult r;
  if (!target.allFinite() || !seed.allFinite() || !reference.allFinite() ||
      !limits.lower_rad.allFinite() || !limits.upper_rad.allFinite() ||
      (limits.lower_rad.array() > limits.upper_rad.array()).any()) {
    r.status = IkStatus::kInvalidInput;
    r.q_rad = seed.allFinite() ? seed : Vector7d::Zero();
    r.error_m = std::numeric_limits<double>::infinity();
    return r;
  }
  Vector3d shoulder;
  const double reach = reach_bound_m(model, shoulder);
  Vector7d q = seed.cwiseMax(limits.lower_rad).cwiseMin(limits.upper_rad);
  if ((target - shoulder).norm() > reach * 1.05) {
    r.status = IkStatus::kUnreachable;
    r.q_rad = q;
    r.error_m = (model.position(q) - target).norm();
    return r;
  }
  const Vector7d qref = reference.cwiseMax(limits.lower_rad).cwiseMin(limits.upper_rad);
  double err = 0.0;
  double prev_err = std::numeric_limits<double>::infinity();
  int stall = 0;
  int it = 0;
  for (; it <= s.max_iterations; ++it) {
    Vector7d dq = ik_step(model, target, q, qref, s, &err);
    const double step = dq.cwiseAbs().maxCoeff();
    if (err <= s.tolerance_m && step <= s.step_tolerance_rad) {
      r.status = IkStatus::kConverged;
      break;
    }
    if (it == s.max_iterations) break;
    if (step > s.max_step_rad) dq *= s.max_step_rad / step;
    q = (q + dq).cwiseMax(limits.lower_rad).cwiseMin(limits.upper_rad);
    // Stall detection: the error no longer shrinks although it is large.
    if (err > 1e3 * s.tolerance_m && err > 0.999 * prev_err) {
      ++stall;
    } else {
      stall = 0;
    }
    prev_err = err;
    if (stall >= 8) break;
  }
  r.q_rad = q;
  r.error_m = err;
  r.iterations = it;
  if (r.status == IkStatus::kConverged) return r;
  // Not converged: tell why.
  if (err <= s.tolerance_m) {
    r.status = IkStatus::kConverged;  // task met; only the null space was still moving
    return r;
  }
  const bool at_limit = ((q - limits.lower_rad).array().abs() < 1e-12).any() ||
                        ((limits.upper_rad - q).array().abs() < 1e-12).any();
  if (at_limit) {
    r.status = IkStatus::kLimitBound;
  } else if (stall >= 8) {
    r.status = IkStatus::kUnreachable;
  } else {
    r.status = IkStatus::kIterationLimit;
  }
  return r;
}

}  // namespace pa10
