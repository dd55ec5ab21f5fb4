#include "pa10/compensator/ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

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

namespace {
/// Limits a solve on `model` can use: one finite, ordered bound pair per joint.
bool limits_fit(const KinematicModel& model, const JointLimits& limits) {
  return limits.lower_rad.size() == model.joints() && limits.upper_rad.size() == model.joints() &&
         limits.lower_rad.allFinite() && limits.upper_rad.allFinite() &&
         !(limits.lower_rad.array() > limits.upper_rad.array()).any();
}
}  // namespace

ReachBound reach_bound(const KinematicModel& model, const JointLimits& limits) {
  // Walk the chain at q = 0: the shoulder is joint 1's axis point moved along that axis by the
  // translations right after it; from there every run of translations between two rotations
  // adds its length (it keeps that length whatever the joints do), prismatic travel adds its
  // largest extent, and the reflector its offset.
  using Op = KinematicModel::Op;
  Matrix3d R = Matrix3d::Identity();
  Vector3d o = Vector3d::Zero(), run = Vector3d::Zero();
  bool started = false, along_axis = false;
  Op::Kind axis_kind = Op::kRz;
  double bound = 0.0;
  for (int i = 0; i < model.op_count(); ++i) {
    const Op& op = model.op(i);
    const bool rotation = op.kind == Op::kRx || op.kind == Op::kRy || op.kind == Op::kRz || op.kind == Op::kRu;
    if (op.wobble) {
      // A joint's wobble: a translation adds at most the sum of its coefficients; a (small)
      // rotation ends the run of translations as any rotation does (which only widens the bound).
      if (!rotation) {
        for (int k = 0; k < op.harmonics; ++k) {
          const int ix = op.param + 2 * kWobbleComponents * k;
          bound += std::abs(model.parameters()[ix]) + std::abs(model.parameters()[ix + 1]);
        }
      } else if (started) {
        bound += run.norm();
        run.setZero();
      }
      continue;
    }
    if (!started) {
      if (op.motion && !model.structure().joint(op.joint).locked) {
        started = true;
        along_axis = rotation && op.kind != Op::kRu;
        axis_kind = op.kind;
        if (!rotation) {
          const double travel = std::max(std::abs(limits.lower_rad[op.joint]), std::abs(limits.upper_rad[op.joint]));
          bound += std::abs(op.value) + travel;
          along_axis = false;
        }
        continue;
      }
      switch (op.kind) {
        case Op::kRx:
        case Op::kRy:
        case Op::kRz: {
          const int a = op.kind - Op::kRx, b = (a + 1) % 3, c = (a + 2) % 3;
          const Vector3d u = R.col(b), v = R.col(c);
          R.col(b) = u * op.c + v * op.s;
          R.col(c) = v * op.c - u * op.s;
          break;
        }
        case Op::kTx:
        case Op::kTy:
        case Op::kTz:
          o += R.col(op.kind - Op::kTx) * (op.value + (op.motion ? model.structure().joint(op.joint).locked_value : 0.0));
          break;
        case Op::kRu: R = R * Eigen::AngleAxisd(op.value + model.structure().joint(op.joint).locked_value,
                                                model.structure().joint(op.joint).axis).toRotationMatrix(); break;
        case Op::kTu: o += R * model.structure().joint(op.joint).axis * (op.value + model.structure().joint(op.joint).locked_value); break;
      }
      if (op.motion && (op.kind == Op::kRx || op.kind == Op::kRy || op.kind == Op::kRz)) {
        // A locked joint before the first driven one: its variable is part of the fixed base.
        const int a = op.kind - Op::kRx, b = (a + 1) % 3, c = (a + 2) % 3;
        const double v = model.structure().joint(op.joint).locked_value;
        const Vector3d u = R.col(b), w = R.col(c);
        R.col(b) = u * std::cos(v) + w * std::sin(v);
        R.col(c) = w * std::cos(v) - u * std::sin(v);
      }
      continue;
    }
    if (along_axis) {
      if (op.kind == Op::kTx + (axis_kind - Op::kRx) && !op.motion) {
        o += R.col(axis_kind - Op::kRx) * op.value;
        continue;
      }
      along_axis = false;
    }
    if (rotation) {
      bound += run.norm();
      run.setZero();
    } else if (op.motion) {
      const double travel = std::max(std::abs(limits.lower_rad[op.joint]), std::abs(limits.upper_rad[op.joint]));
      bound += run.norm() + std::abs(op.value) + travel;
      run.setZero();
    } else {
      run[op.kind == Op::kTu ? 2 : op.kind - Op::kTx] += op.kind == Op::kTu ? std::abs(op.value) : op.value;
    }
  }
  bound += run.norm();
  bound += model.parameters().segment<3>(model.structure().reflector()).norm();
  return ReachBound{o, bound};
}

namespace {
/// A B^T of two 3 x n Jacobians, each sum in the order Eigen's dynamic-size products take (the
/// same doubles, bit for bit; the test "ik_step's written-out products" compares them), without
/// their size dispatch in the loop.
Matrix3d product_t(const JointJacobian& A, const JointJacobian& B) noexcept {
  const int n = static_cast<int>(A.cols());
  Matrix3d M;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      double sum = A(a, 0) * B(b, 0);
      for (int k = 1; k < n; ++k) sum += A(a, k) * B(b, k);
      M(a, b) = sum;
    }
  }
  return M;
}

/// lambda^2 for the Gram matrix J J^T: damping only near a singularity. sigma_min^2 =
/// lambda_min(J J^T) >= 4 det / trace^2 (since lambda_mid * lambda_max <= (trace / 2)^2): when
/// that cheap bound clears the threshold, no eigen-decomposition is needed.
double damping2(const Matrix3d& JJt, const IkOptions& s) noexcept {
  const double thr2 = s.singular_threshold * s.singular_threshold;
  const double tr = JJt.trace();
  if (4.0 * JJt.determinant() >= thr2 * tr * tr) return 0.0;
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig;
  eig.computeDirect(JJt, Eigen::EigenvaluesOnly);
  const double smin2 = std::max(eig.eigenvalues()[0], 0.0);
  return smin2 < thr2 ? s.damping * s.damping * (1.0 - smin2 / thr2) : 0.0;
}

/// J^T y for a 3-vector y, written out over the joints.
JointVector transpose_times(const JointJacobian& J, const Vector3d& y) noexcept {
  const int n = static_cast<int>(J.cols());
  JointVector out(n);
  for (int k = 0; k < n; ++k) out[k] = J(0, k) * y[0] + J(1, k) * y[1] + J(2, k) * y[2];
  return out;
}

Vector3d times(const JointJacobian& J, const JointVector& v) noexcept {
  const int n = static_cast<int>(J.cols());
  Vector3d Jv = J.col(0) * v[0];
  for (int k = 1; k < n; ++k) Jv += J.col(k) * v[k];
  return Jv;
}
}  // namespace

JointVector ik_step(const KinematicModel& model, const Vector3d& target, const JointVector& q, const JointVector& qref,
                    const IkOptions& s, double* error_m, Vector3d* position_m, const KinematicModel* family) noexcept {
  Vector3d p;
  JointJacobian J;
  model.position_and_jacobian(q, p, J);
  if (position_m) *position_m = p;
  model.zero_locked(J);  // a locked axis is not driven
  const int n = static_cast<int>(J.cols());
  if (n == 0) return JointVector();  // the empty chain: nothing to move
  const Vector3d e = target - p;
  if (error_m) *error_m = e.norm();
  JointVector v = s.nullspace_gain * (qref - q);
  const ChainStructure& cs = model.structure();
  for (int j = 0; j < n; ++j) {
    if (cs.joint(j).locked) v[j] = 0.0;  // J's column is zero there: the task's share is 0 too
  }
  const Matrix3d JJt = product_t(J, J);
  if (family == nullptr) {
    // dq = J^T y1 (the task) + v - J^T y2 (the null space's share of the pull toward qref).
    const Eigen::LDLT<Matrix3d> ldlt(JJt + damping2(JJt, s) * Matrix3d::Identity());
    const JointVector task = transpose_times(J, ldlt.solve(e));
    const JointVector null = v - transpose_times(J, ldlt.solve(times(J, v)));
    return task + null;
  }
  // In the family: the step b = Nf v along the family's null space (Nf = I - Jf+ Jf) brings the
  // posture to the family's stationarity, and a = Jf^T y in the family's row space puts the model
  // on the target with it: J (a + b) = e, i.e. (J Jf^T) y = e - J b. Both hold to first order in
  // the step (it is the plain step when the family is the model); what is left, the family's
  // curvature over the step times the pull, shrinks by that factor each iteration.
  Vector3d pf;
  JointJacobian Jf;
  family->position_and_jacobian(q, pf, Jf);
  family->zero_locked(Jf);
  const Matrix3d Gf = product_t(Jf, Jf);
  const Eigen::LDLT<Matrix3d> ldlt_f(Gf + damping2(Gf, s) * Matrix3d::Identity());
  const JointVector b = v - transpose_times(Jf, ldlt_f.solve(times(Jf, v)));
  const Matrix3d M = product_t(J, Jf) + damping2(JJt, s) * Matrix3d::Identity();
  const Vector3d y = M.partialPivLu().solve(e - times(J, b));
  return transpose_times(Jf, y) + b;
}

IkResult solve_position_ik(const KinematicModel& model, const JointLimits& limits,
                           const Vector3d& target, const JointVector& seed,
                           const JointVector& reference, const IkOptions& s) {
  // Limits that do not fit the model are refused by the solve below before the bound is used.
  const ReachBound reach = limits_fit(model, limits) ? reach_bound(model, limits) : ReachBound{};
  return solve_position_ik(model, limits, target, seed, reference, s, reach);
}

IkResult solve_position_ik(const KinematicModel& model, const JointLimits& limits,
                           const Vector3d& target, const JointVector& seed,
                           const JointVector& reference, const IkOptions& s, const ReachBound& reach,
                           const KinematicModel* family) {
  IkResult r;
  if (!target.allFinite() || !seed.allFinite() || !reference.allFinite() || seed.size() != model.joints() ||
      reference.size() != model.joints() || !limits_fit(model, limits) ||
      (family != nullptr && family->joints() != model.joints())) {
    r.status = IkStatus::kInvalidInput;
    r.q_rad = seed.allFinite() ? seed : JointVector(JointVector::Zero(model.joints()));
    r.error_m = std::numeric_limits<double>::infinity();
    return r;
  }
  JointVector q = seed.cwiseMax(limits.lower_rad).cwiseMin(limits.upper_rad);
  if ((target - reach.shoulder_m).norm() > reach.bound_m * 1.05) {
    r.status = IkStatus::kUnreachable;
    r.q_rad = q;
    r.error_m = (model.position(q) - target).norm();
    return r;
  }
  const JointVector qref = reference.cwiseMax(limits.lower_rad).cwiseMin(limits.upper_rad);
  double err = 0.0;
  double prev_err = std::numeric_limits<double>::infinity();
  int stall = 0;
  int it = 0;
  for (; it <= s.max_iterations; ++it) {
    Vector3d at;
    JointVector dq = ik_step(model, target, q, qref, s, &err, &at, family);
    const double step = dq.cwiseAbs().maxCoeff();
    if (err <= s.tolerance_m && step <= s.step_tolerance_rad) {
      r.status = IkStatus::kConverged;
      r.has_position = true;  // q is where the last step evaluated the model
      r.position_m = at;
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
  bool at_limit = false;
  for (int j = 0; j < model.joints(); ++j) {
    if (model.structure().joint(j).locked) continue;
    at_limit = at_limit || std::abs(q[j] - limits.lower_rad[j]) < 1e-12 || std::abs(limits.upper_rad[j] - q[j]) < 1e-12;
  }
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
