#pragma once
/// @file mlp.hpp
/// Fixed-size evaluation of the Method II network: In -> kHidden (tanh) -> 7 (linear), with
/// input and output normalisation: y = out_mean + out_scale .* (W2 tanh(W1 ((x - in_mean) ./ in_scale) + b1) + b2).
/// In = 3 (tip position in the tracker frame, m; the paper's network) or 7 (joint angles, rad).
#include "pa10/compensator/parameters.hpp"

#include <Eigen/Core>

#include <cmath>

#ifndef PA10_MLP_HIDDEN
#define PA10_MLP_HIDDEN 100
#endif

namespace pa10 {

inline constexpr int kHidden = PA10_MLP_HIDDEN;

template <int In>
struct Mlp {
  static constexpr int kIn = In;
  using Input = Eigen::Matrix<double, In, 1>;
  Eigen::Matrix<double, kHidden, In> W1 = Eigen::Matrix<double, kHidden, In>::Zero();
  Eigen::Matrix<double, kHidden, 1> b1 = Eigen::Matrix<double, kHidden, 1>::Zero();
  Eigen::Matrix<double, kNumJoints, kHidden> W2 = Eigen::Matrix<double, kNumJoints, kHidden>::Zero();
  Vector7d b2 = Vector7d::Zero();
  Input in_mean = Input::Zero();
  Input in_scale = Input::Ones();
  Vector7d out_mean = Vector7d::Zero();
  Vector7d out_scale = Vector7d::Ones();

  /// Evaluate; no allocation (all fixed-size).
  Vector7d evaluate(const Input& x) const {
    const Input xn = (x - in_mean).cwiseQuotient(in_scale);
    Eigen::Matrix<double, kHidden, 1> h = W1 * xn + b1;
    for (int i = 0; i < kHidden; ++i) h[i] = std::tanh(h[i]);
    return out_mean + out_scale.cwiseProduct(W2 * h + b2);
  }
  bool all_finite() const {
    return W1.allFinite() && b1.allFinite() && W2.allFinite() && b2.allFinite() &&
           in_mean.allFinite() && in_scale.allFinite() && out_mean.allFinite() &&
           out_scale.allFinite() && (in_scale.array() > 0).all() && (out_scale.array() > 0).all();
  }
};

}  // namespace pa10
