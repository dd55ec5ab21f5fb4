#pragma once
/// @file mlp.hpp
/// Fixed-size evaluation of the Method II network: In -> kHidden (tanh) -> N (linear, one
/// output per joint), with input and output normalisation:
///   y = out_mean + out_scale .* (W2 tanh(W1 ((x - in_mean) ./ in_scale) + b1) + b2).
/// In = 3 (tip position in the tracker frame, m; the paper's network) or kJointInput (the N
/// joint angles, rad). N and a joint input's size are set at run time, storage is fixed
/// (at most kMaxJoints), so evaluation never allocates.
///
/// The hidden layer runs in `Scalar` (float by default: Eigen's vectorised float tanh, 4 lanes
/// per SSE register; the weights are trained in double and rounded once). Float keeps a relative
/// precision of ~1e-7 of a correction of ~1e-3 rad, i.e. ~1e-10 rad; the benchmark
/// (pa10_bench_compensator) measures float, double with the exp form, and double std::tanh.
#include "pa10/compensator/parameters.hpp"

#include <Eigen/Core>

#include <cmath>
#include <type_traits>

#ifndef PA10_MLP_HIDDEN
#define PA10_MLP_HIDDEN 100
#endif

namespace pa10 {

inline constexpr int kHidden = PA10_MLP_HIDDEN;
/// The input size of a network on the joint angles (set at run time, at most kMaxJoints).
inline constexpr int kJointInput = Eigen::Dynamic;

template <int In, class Scalar = float>
struct Mlp {
  static constexpr int kIn = In;
  static constexpr int kMaxIn = In == Eigen::Dynamic ? kMaxJoints : In;
  using Input = Eigen::Matrix<double, In, 1, 0, kMaxIn, 1>;
  using Hidden = Eigen::Matrix<Scalar, kHidden, 1>;
  using Output = JointVector;
  Eigen::Matrix<Scalar, kHidden, In, 0, kHidden, kMaxIn> W1 = zero_w1();
  Hidden b1 = Hidden::Zero();
  /// Row-major so that W2 * h is N dot products of length kHidden (vectorises; measured).
  Eigen::Matrix<Scalar, Eigen::Dynamic, kHidden, Eigen::RowMajor, kMaxJoints, kHidden> W2 =
      Eigen::Matrix<Scalar, Eigen::Dynamic, kHidden, Eigen::RowMajor, kMaxJoints, kHidden>::Zero(0, kHidden);
  Output b2 = Output::Zero(0);
  Input in_mean = zero_in();
  Input in_scale = Input::Ones(in_mean.size());
  Output out_mean = Output::Zero(0);
  Output out_scale = Output::Ones(0);

  int outputs() const { return static_cast<int>(b2.size()); }

  /// Evaluate; no allocation (all fixed-size), vectorised tanh.
  Output evaluate(const Input& x) const {
    const Eigen::Matrix<Scalar, In, 1, 0, kMaxIn, 1> xn = (x - in_mean).cwiseQuotient(in_scale).template cast<Scalar>();
    Hidden h = W1 * xn + b1;
    if constexpr (std::is_same_v<Scalar, float>) {
      h = h.array().tanh().matrix();  // Eigen's vectorised float tanh
    } else {
      h = (Scalar(1) - Scalar(2) / ((Scalar(2) * h.array()).exp() + Scalar(1))).matrix();
    }
    const Output y = output_layer(h);
    return out_mean + out_scale.cwiseProduct(y);
  }
  /// Reference evaluation with std::tanh per hidden unit (for the benchmark and tests).
  Output evaluate_scalar(const Input& x) const {
    const Eigen::Matrix<Scalar, In, 1, 0, kMaxIn, 1> xn = (x - in_mean).cwiseQuotient(in_scale).template cast<Scalar>();
    Hidden h = W1 * xn + b1;
    for (int i = 0; i < kHidden; ++i) h[i] = std::tanh(h[i]);
    const Output y = output_layer(h);
    return out_mean + out_scale.cwiseProduct(y);
  }
  bool all_finite() const {
    return W1.allFinite() && b1.allFinite() && W2.allFinite() && b2.allFinite() &&
           in_mean.allFinite() && in_scale.allFinite() && out_mean.allFinite() &&
           out_scale.allFinite() && (in_scale.array() > 0).all() && (out_scale.array() > 0).all();
  }
  /// Load from double matrices of the right shape (weights rounded to Scalar once).
  template <class M1, class V1, class M2, class V2, class VI, class VO>
  void set(const M1& w1, const V1& bias1, const M2& w2, const V2& bias2, const VI& imean, const VI& iscale,
           const VO& omean, const VO& oscale) {
    W1 = w1.template cast<Scalar>();
    b1 = bias1.template cast<Scalar>();
    W2 = w2.template cast<Scalar>();
    b2 = bias2;
    in_mean = imean;
    in_scale = iscale;
    out_mean = omean;
    out_scale = oscale;
  }

 private:
  /// W2 h + b2 as one contiguous dot product per output (row-major W2).
  Output output_layer(const Hidden& h) const {
    Output y(b2.size());
    for (Eigen::Index i = 0; i < y.size(); ++i) y[i] = static_cast<double>(W2.row(i).dot(h.transpose())) + b2[i];
    return y;
  }
  static Input zero_in() { return Input::Zero(In == Eigen::Dynamic ? 0 : In); }
  static Eigen::Matrix<Scalar, kHidden, In, 0, kHidden, kMaxIn> zero_w1() {
    return Eigen::Matrix<Scalar, kHidden, In, 0, kHidden, kMaxIn>::Zero(kHidden, In == Eigen::Dynamic ? 0 : In);
  }
};

}  // namespace pa10
