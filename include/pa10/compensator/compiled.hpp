#pragma once
/// @file compiled.hpp
/// Compensator parameters from weights compiled into the binary: include the header written by
/// `pa10cal export-header` (namespace pa10::compiled) *before* this one, then call
/// `pa10::make_compiled_params()`. No file is read at run time.
#include "pa10/compensator/compensator.hpp"

#include <string>

namespace pa10 {

template <int Unused = 0>
bool make_compiled_params(CompensatorParams& p, const CompensatorOptions& s = {}, std::string* why = nullptr) {
  namespace c = ::pa10::compiled;
  p = CompensatorParams{};
  p.model = KinematicModel(Eigen::Map<const ParamVector>(c::kParameters.data()));
  p.nominal = KinematicModel(Eigen::Map<const ParamVector>(c::kNominalRegistered.data()));
  p.limits = {Eigen::Map<const Vector7d>(c::kLowerLimits.data()), Eigen::Map<const Vector7d>(c::kUpperLimits.data())};
  p.reference = Eigen::Map<const Vector7d>(c::kReferencePosture.data());
  p.settings = s;
  if constexpr (c::kNetworkInput != 0) {
    static_assert(c::kHidden == ::pa10::kHidden, "compiled network's hidden size differs from PA10_MLP_HIDDEN");
    constexpr int in = c::kInputs;
    constexpr int RM = Eigen::RowMajor;
    const Eigen::Map<const Eigen::Matrix<double, ::pa10::kHidden, in, in == 1 ? Eigen::ColMajor : RM>> W1(c::kW1.data());
    const Eigen::Map<const Eigen::Matrix<double, ::pa10::kHidden, 1>> b1(c::kB1.data());
    const Eigen::Map<const Eigen::Matrix<double, kNumJoints, ::pa10::kHidden, RM>> W2(c::kW2.data());
    const Eigen::Map<const Vector7d> b2(c::kB2.data()), om(c::kOutputMean.data()), os(c::kOutputScale.data());
    const Eigen::Map<const Eigen::Matrix<double, in, 1>> im(c::kInputMean.data()), is(c::kInputScale.data());
    if constexpr (c::kNetworkInput == 1) {
      p.input = NetworkInput::kPosition;
      p.net_position.set(W1, b1, W2, b2, im, is, om, os);
    } else {
      p.input = NetworkInput::kJoints;
      p.net_joints.set(W1, b1, W2, b2, im, is, om, os);
    }
  }
  return p.finalize(why);
}

}  // namespace pa10
