#include "pa10/compensator/kinematics.hpp"

#include <cmath>

namespace pa10 {

struct KinematicModel::Frames {
  // axis[j], origin[j]: joint j's rotation axis and a point on it (frame j-1), tracker frame.
  std::array<Vector3d, kNumJoints> axis;
  std::array<Vector3d, kNumJoints> origin;
  // xaxis[j], xorigin[j]: x axis and origin of link frame j+1 (after joint j), tracker frame.
  std::array<Vector3d, kNumJoints> xaxis;
  std::array<Vector3d, kNumJoints> xorigin;
  Matrix3d R_tracker_flange;
  Vector3d tip;
};

KinematicModel::KinematicModel(const ParamVector& p) : p_(p) {
  R_tracker_base_ = rpy_to_matrix<double>(p[param::kBaseRoll], p[param::kBasePitch],
                                          p[param::kBaseYaw]);
  t_tracker_base_ = Vector3d(p[param::kBaseX], p[param::kBaseY], p[param::kBaseZ]);
  for (int j = 0; j < kNumJoints; ++j) {
    ca_[j] = std::cos(p[param::dh(j, param::kAlpha)]);
    sa_[j] = std::sin(p[param::dh(j, param::kAlpha)]);
    d_[j] = p[param::dh(j, param::kD)];
    a_[j] = p[param::dh(j, param::kA)];
    theta_[j] = p[param::dh(j, param::kTheta)];
  }
  reflector_ = p.segment<3>(param::kReflector);
  nongeometric_ = !p.tail<kNumParams - kNumGeometricParams>().isZero(0.0);
}

void KinematicModel::chain(const Vector7d& qe, Frames& f) const {
  Matrix3d R = R_tracker_base_;
  Vector3d o = t_tracker_base_;
  for (int j = 0; j < kNumJoints; ++j) {
    f.axis[j] = R.col(2);
    f.origin[j] = o;
    const double th = qe[j] + theta_[j];
    const double ct = std::cos(th), st = std::sin(th);
    // R * Rz(th): new x and y columns; z unchanged.
    const Vector3d x = R.col(0) * ct + R.col(1) * st;
    const Vector3d y = R.col(1) * ct - R.col(0) * st;
    const Vector3d z = R.col(2);
    o += z * d_[j] + x * a_[j];
    // then Rx(alpha): y' = y ca + z sa, z' = -y sa + z ca
    R.col(0) = x;
    R.col(1) = y * ca_[j] + z * sa_[j];
    R.col(2) = z * ca_[j] - y * sa_[j];
    f.xaxis[j] = x;
    f.xorigin[j] = o;
  }
  f.R_tracker_flange = R;
  f.tip = o + R * reflector_;
}

Vector3d KinematicModel::position(const Vector7d& q) const {
  Frames f;
  if (nongeometric_) {
    chain(q + joint_deflection<double, double>(q, p_), f);
  } else {
    chain(q, f);
  }
  return f.tip;
}

namespace {
/// d(dq)/dq of the non-geometric model (7x7, diagonal plus the compliance cross terms).
Matrix7d deflection_jacobian(const Vector7d& q, const ParamVector& p) {
  Matrix7d D = Matrix7d::Zero();
  for (int j = 0; j < kNumJoints; ++j) {
    const double s1 = std::sin(q[j]), c1 = std::cos(q[j]);
    const double s2 = 2.0 * s1 * c1, c2 = c1 * c1 - s1 * s1;
    D(j, j) = p[param::gear(j, param::kG1s)] * c1 - p[param::gear(j, param::kG1c)] * s1 +
              2.0 * p[param::gear(j, param::kG2s)] * c2 - 2.0 * p[param::gear(j, param::kG2c)] * s2;
  }
  const double c2 = std::cos(q[1]), c24 = std::cos(q[1] + q[3]);
  D(1, 1) += p[param::kCompliance] * c2 + p[param::kCompliance + 1] * c24;
  D(1, 3) += p[param::kCompliance + 1] * c24;
  D(3, 1) += p[param::kCompliance + 2] * c24;
  D(3, 3) += p[param::kCompliance + 2] * c24;
  return D;
}
}  // namespace

void KinematicModel::position_and_jacobian(const Vector7d& q, Vector3d& p, Jacobian3x7& J) const {
  Frames f;
  if (nongeometric_) {
    chain(q + joint_deflection<double, double>(q, p_), f);
  } else {
    chain(q, f);
  }
  p = f.tip;
  for (int j = 0; j < kNumJoints; ++j) J.col(j) = f.axis[j].cross(p - f.origin[j]);
  if (nongeometric_) J = J + J * deflection_jacobian(q, p_);
}

void KinematicModel::parameter_jacobian(const Vector7d& q, Vector3d& p, ParamJacobian& J) const {
  Frames f;
  chain(q + joint_deflection<double, double>(q, p_), f);
  p = f.tip;
  const Vector3d rel = p - t_tracker_base_;
  // Base pose.
  J.block<3, 3>(0, 0).setIdentity();
  const double yaw = p_[param::kBaseYaw], pitch = p_[param::kBasePitch];
  const Vector3d ez(0, 0, 1);
  const Vector3d ey_yaw(-std::sin(yaw), std::cos(yaw), 0);  // Rz(yaw) * e_y
  const Vector3d ex_yp = rpy_to_matrix<double>(0.0, pitch, yaw).col(0);  // Rz Ry e_x
  J.col(param::kBaseRoll) = ex_yp.cross(rel);
  J.col(param::kBasePitch) = ey_yaw.cross(rel);
  J.col(param::kBaseYaw) = ez.cross(rel);
  // DH.
  std::array<Vector3d, kNumJoints> jt{};
  for (int j = 0; j < kNumJoints; ++j) {
    jt[j] = f.axis[j].cross(p - f.origin[j]);
    J.col(param::dh(j, param::kTheta)) = jt[j];
    J.col(param::dh(j, param::kD)) = f.axis[j];
    J.col(param::dh(j, param::kA)) = f.xaxis[j];
    J.col(param::dh(j, param::kAlpha)) = f.xaxis[j].cross(p - f.xorigin[j]);
  }
  // Reflector offset: columns of R_tracker_flange.
  J.block<3, 3>(0, param::kReflector) = f.R_tracker_flange;
  // Gear harmonics and compliance act through the joint angle.
  for (int j = 0; j < kNumJoints; ++j) {
    const double s1 = std::sin(q[j]), c1 = std::cos(q[j]);
    J.col(param::gear(j, param::kG1s)) = jt[j] * s1;
    J.col(param::gear(j, param::kG1c)) = jt[j] * c1;
    J.col(param::gear(j, param::kG2s)) = jt[j] * (2.0 * s1 * c1);
    J.col(param::gear(j, param::kG2c)) = jt[j] * (c1 * c1 - s1 * s1);
  }
  const double s24 = std::sin(q[1] + q[3]);
  J.col(param::kCompliance) = jt[1] * std::sin(q[1]);
  J.col(param::kCompliance + 1) = jt[1] * s24;
  J.col(param::kCompliance + 2) = jt[3] * s24;
}

}  // namespace pa10
