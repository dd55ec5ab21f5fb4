#pragma once
/// @file residual.hpp
/// Fixed-size evaluation of the residual model (docs/residual-model.md): the mean of a Gaussian
/// process over the calibration poses that predicts what the calibrated kinematic model still
/// gets wrong, as a function of the joint angles,
///
///     r(q) = sum_i alpha_i exp(-|z(q) - z_i|^2 / 2)          [m, tracker frame, 3 outputs]
///     z(q) = W [sin q_j, cos q_j (joints that vary in the data) ; x_model(q) - x_center]
///
/// with W the diagonal of inverse length scales (one per input, found by marginal likelihood,
/// calib/residual.hpp) and z_i the support poses (the calibration measurements). The same
/// squared distances give the distance to the data, d(q) = min_i |z(q) - z_i| (in length
/// scales): the compensator flags targets farther from every calibration pose than
/// `coverage_radius` (the largest distance of a calibration pose to its nearest other support
/// pose, calib::coverage_radius).
///
/// Storage is fixed at compile time (`kResidualMaxSupport` support poses, 2 * kMaxJoints + 3 inputs);
/// `evaluate()` is noexcept and allocation-free (tests/test_allocations.cpp), its cost is linear
/// in the number of support poses (pa10_bench_compensator measures it).
#include "pa10/compensator/parameters.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>

#ifndef PA10_RESIDUAL_MAX_SUPPORT
#define PA10_RESIDUAL_MAX_SUPPORT 256
#endif

namespace pa10 {

inline constexpr int kResidualMaxSupport = PA10_RESIDUAL_MAX_SUPPORT;
inline constexpr int kResidualMaxInputs = 2 * kMaxJoints + 3;

/// Which inputs the residual model reads, and how it scales them (shared by the fit and the
/// evaluation so that both compute the same z).
struct ResidualInputs {
  int joints = 0;                             ///< the arm's joint count
  std::array<bool, kMaxJoints> joint_used{};  ///< sin/cos of q_j are inputs
  bool position_used = false;                 ///< the model's position is an input
  Vector3d position_center_m = Vector3d::Zero();
  /// The axes the position input is taken along: f = A (x - center), x in the tracker frame.
  /// The identity where the model was fitted; a calibration moved to a new tracker station
  /// (calib/station.hpp) carries the rotation back to the frame it was fitted in.
  Eigen::Matrix3d position_axes = Eigen::Matrix3d::Identity();
  int count() const {
    int n = position_used ? 3 : 0;
    for (bool b : joint_used) n += b ? 2 : 0;
    return n;
  }
  /// Unscaled inputs (sin q_j, cos q_j for the used joints in order; then x - center [m]).
  template <class Out>
  void features(const JointVector& q, const Vector3d& x_model, Out& f) const {
    int k = 0;
    for (int j = 0; j < joints; ++j) {
      if (!joint_used[j]) continue;
      f[k++] = std::sin(q[j]);
      f[k++] = std::cos(q[j]);
    }
    if (position_used) {
      const Vector3d v = position_axes * (x_model - position_center_m);  // exact for the identity
      for (int c = 0; c < 3; ++c) f[k++] = v[c];
    }
  }
};

struct ResidualField {
  using Inputs = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kResidualMaxInputs, 1>;
  /// The kernel runs in float (4 lanes per SSE register, Eigen's vectorised exp), column-major
  /// so that each input is one contiguous pass over the support poses; squared distances are
  /// summed from differences (no |a|^2 + |b|^2 - 2ab cancellation), the weights stay double.
  /// Float's relative 6e-8 on the kernel values, times weights that can be much larger than r,
  /// moves r by up to 0.2 um in the benchmark's 256-pose case (pa10_bench_compensator prints the
  /// largest difference to the double evaluation): below the loop's 1 um and the tracker's
  /// ~10 um, and 2x faster.
  using Support = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                kResidualMaxSupport, kResidualMaxInputs>;
  using SupportVector = Eigen::Matrix<float, Eigen::Dynamic, 1, 0, kResidualMaxSupport, 1>;
  using Weights = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kResidualMaxSupport, 3>;

  ResidualInputs inputs;
  Inputs inverse_length;  ///< per input
  Support z;              ///< scaled support inputs, one row per support pose
  Weights alpha;          ///< GP weights times the signal variance [m]; zero: coverage only
  bool has_mean = false;  ///< alpha is not all zero (a residual model, not only a data region)
  double coverage_radius = 0.0;  ///< distances above this are outside the data [length scales]

  int support() const { return static_cast<int>(z.rows()); }
  bool empty() const { return z.rows() == 0; }
  /// A distance from evaluate() within the data (always, when there are no data to compare with).
  bool covers(double distance) const { return empty() || distance <= coverage_radius; }

  /// Set from unscaled support inputs F (N x inputs), the inverse length scales, the weights and
  /// the coverage radius (calib::coverage_radius computes it from the calibration poses).
  template <class MF, class VW, class MA>
  bool set(const ResidualInputs& in, const MF& F, const VW& inv_len, const MA& weights, double radius) {
    if (F.rows() > kResidualMaxSupport || F.cols() != in.count() || inv_len.size() != in.count() ||
        weights.rows() != F.rows() || weights.cols() != 3) {
      return false;
    }
    inputs = in;
    inverse_length = inv_len;
    z.resize(F.rows(), F.cols());
    for (Eigen::Index i = 0; i < F.rows(); ++i) {
      for (Eigen::Index c = 0; c < F.cols(); ++c) z(i, c) = static_cast<float>(F(i, c) * inv_len[c]);
    }
    alpha = weights;
    has_mean = alpha.size() > 0 && alpha.cwiseAbs().maxCoeff() > 0;
    coverage_radius = radius;
    return z.allFinite() && alpha.allFinite() && std::isfinite(coverage_radius) && coverage_radius >= 0;
  }

  /// Residual r(q) [m] (zero without a mean) and the distance to the data [length scales].
  /// x_model: the calibrated model's position at q (an input when position_used).
  /// (compensator/src/residual.cpp, compiled with full vectorisation.)
  Vector3d evaluate(const JointVector& q, const Vector3d& x_model, double* distance = nullptr) const noexcept;
};

}  // namespace pa10
