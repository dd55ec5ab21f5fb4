#pragma once
/// @file kinematics.hpp
/// Forward kinematics of the reflector in the tracker frame, joint and parameter Jacobians.
/// Everything here is fixed-size and allocation-free (tests/test_allocations.cpp proves it).
/// Frames and units: frames.hpp. Parameter layout: parameters.hpp.
#include "pa10/compensator/parameters.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace pa10 {

using Matrix3d = Eigen::Matrix<double, 3, 3>;
using Jacobian3x7 = Eigen::Matrix<double, 3, kNumJoints>;
using ParamJacobian = Eigen::Matrix<double, 3, kNumParams>;
using Matrix7d = Eigen::Matrix<double, kNumJoints, kNumJoints>;

/// Rotation of the base pose: R = Rz(yaw) * Ry(pitch) * Rx(roll).
template <class T>
Eigen::Matrix<T, 3, 3> rpy_to_matrix(const T& roll, const T& pitch, const T& yaw) {
  using std::cos;
  using std::sin;
  const T cr = cos(roll), sr = sin(roll), cp = cos(pitch), sp = sin(pitch), cy = cos(yaw),
          sy = sin(yaw);
  Eigen::Matrix<T, 3, 3> R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

/// Non-geometric joint deflection dq(q) of Eq. 2-4 (gear harmonics + compliance of joints 2, 4).
template <class T, class PT>
Eigen::Matrix<T, kNumJoints, 1> joint_deflection(const Eigen::Matrix<T, kNumJoints, 1>& q,
                                                 const Eigen::Matrix<PT, kNumParams, 1>& p) {
  using std::cos;
  using std::sin;
  Eigen::Matrix<T, kNumJoints, 1> dq;
  for (int j = 0; j < kNumJoints; ++j) {
    const T s1 = sin(q[j]), c1 = cos(q[j]);
    const T s2 = T(2) * s1 * c1, c2 = c1 * c1 - s1 * s1;
    dq[j] = static_cast<T>(p[param::gear(j, param::kG1s)]) * s1 + static_cast<T>(p[param::gear(j, param::kG1c)]) * c1 +
            static_cast<T>(p[param::gear(j, param::kG2s)]) * s2 + static_cast<T>(p[param::gear(j, param::kG2c)]) * c2;
  }
  const T s2 = sin(q[1]), s24 = sin(q[1] + q[3]);
  dq[1] += static_cast<T>(p[param::kCompliance]) * s2 + static_cast<T>(p[param::kCompliance + 1]) * s24;
  dq[3] += static_cast<T>(p[param::kCompliance + 2]) * s24;
  return dq;
}

/// Reflector position in the tracker frame [m] for joint angles q [rad] and the 68 parameters.
/// Templated on the scalar so that calibration, tests and autodiff can reuse the same code.
template <class T, class PT>
Eigen::Matrix<T, 3, 1> reflector_in_tracker(const Eigen::Matrix<T, kNumJoints, 1>& q,
                                            const Eigen::Matrix<PT, kNumParams, 1>& p) {
  using std::cos;
  using std::sin;
  const Eigen::Matrix<T, kNumJoints, 1> qe = q + joint_deflection<T, PT>(q, p);
  Eigen::Matrix<T, 3, 3> R =
      rpy_to_matrix<T>(static_cast<T>(p[param::kBaseRoll]), static_cast<T>(p[param::kBasePitch]), static_cast<T>(p[param::kBaseYaw]));
  Eigen::Matrix<T, 3, 1> o(static_cast<T>(p[param::kBaseX]), static_cast<T>(p[param::kBaseY]), static_cast<T>(p[param::kBaseZ]));
  for (int j = 0; j < kNumJoints; ++j) {
    const T th = qe[j] + static_cast<T>(p[param::dh(j, param::kTheta)]);
    const T al = static_cast<T>(p[param::dh(j, param::kAlpha)]);
    const T ct = cos(th), st = sin(th), ca = cos(al), sa = sin(al);
    Eigen::Matrix<T, 3, 3> A;
    A << ct, -st * ca, st * sa,  //
        st, ct * ca, -ct * sa,   //
        T(0), sa, ca;
    const Eigen::Matrix<T, 3, 1> t(static_cast<T>(p[param::dh(j, param::kA)]) * ct,
                                   static_cast<T>(p[param::dh(j, param::kA)]) * st,
                                   static_cast<T>(p[param::dh(j, param::kD)]));
    o += R * t;
    R = R * A;
  }
  const Eigen::Matrix<T, 3, 1> r(static_cast<T>(p[param::kReflector]), static_cast<T>(p[param::kReflector + 1]),
                                 static_cast<T>(p[param::kReflector + 2]));
  return o + R * r;
}

/// The kinematic model: a parameter vector with the quantities the hot path needs precomputed.
/// Read-only after construction (build it once, share it).
class KinematicModel {
 public:
  KinematicModel() : KinematicModel(ParamVector::Zero()) {}
  explicit KinematicModel(const ParamVector& p);

  const ParamVector& parameters() const { return p_; }
  /// True if any non-geometric (Method I) parameter is non-zero.
  bool has_nongeometric() const { return nongeometric_; }

  /// Reflector position in the tracker frame [m].
  Vector3d position(const Vector7d& q) const;
  /// Position and the 3x7 Jacobian d p / d q (including d(dq)/dq of the non-geometric terms).
  void position_and_jacobian(const Vector7d& q, Vector3d& p, Jacobian3x7& J) const;
  /// Position and the 3x68 Jacobian d p / d parameters.
  void parameter_jacobian(const Vector7d& q, Vector3d& p, ParamJacobian& J) const;

 private:
  struct Frames;  // origins and axes along the chain, see kinematics.cpp
  void chain(const Vector7d& q_effective, Frames& f) const;

  ParamVector p_;
  Matrix3d R_tracker_base_;
  Vector3d t_tracker_base_;
  std::array<double, kNumJoints> ca_{}, sa_{}, d_{}, a_{}, theta_{};
  Vector3d reflector_;
  bool nongeometric_ = false;
};

}  // namespace pa10
