#pragma once
/// @file rotation.hpp
/// Small rotations and rotation averages, as the offline code and the emulators use them
/// (not the control loop): the exponential and logarithm of SO(3) as rotation vectors
/// (axis x angle, rad), and the rotation nearest to a 3 x 3 matrix.
#include "pa10/compensator/kinematics.hpp"  // Vector3d, Matrix3d

#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace pa10 {

/// Log of a rotation matrix: axis * angle (0 for the identity).
inline Vector3d rotation_log(const Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

/// The rotation of rotation vector w (the identity for w = 0).
inline Matrix3d rotation_exp(const Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-300) return Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

/// The rotation nearest to M in the Frobenius norm (U diag(1, 1, det) V^T of M's SVD): the chordal
/// mean of rotations when M is their sum; the Kabsch rotation b ~ R a when M = sum b a^T.
inline Matrix3d nearest_rotation(const Matrix3d& M) {
  const Eigen::JacobiSVD<Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d D = Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

}  // namespace pa10
