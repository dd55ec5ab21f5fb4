#pragma once
/// @file compiled.hpp
/// Compensator parameters from weights compiled into the binary: include the header written by
/// `pa10cal export-header` (namespace pa10::compiled) *before* this one, then call
/// `pa10::make_compiled_params()`. No file is read at run time.
#include "pa10/compensator/compensator.hpp"

#include <string>
#include <vector>

namespace pa10 {

template <int Unused = 0>
bool make_compiled_params(CompensatorParams& p, const CompensatorOptions& s = {}, std::string* why = nullptr) {
  namespace c = ::pa10::compiled;
  p = CompensatorParams{};
  constexpr int n = c::kJoints;
  std::array<JointStructure, kMaxJoints> js{};
  for (int j = 0; j < n; ++j) {
    JointStructure& s_j = js[static_cast<std::size_t>(j)];
    s_j.type = static_cast<JointType>(static_cast<int>(c::kJointType[j]));
    s_j.convention = static_cast<Convention>(static_cast<int>(c::kJointConvention[j]));
    s_j.locked = c::kJointLocked[j] != 0;
    s_j.locked_value = c::kJointLockedValue[j];
    s_j.axis = Vector3d(c::kJointAxis[3 * j], c::kJointAxis[3 * j + 1], c::kJointAxis[3 * j + 2]);
    s_j.periods = static_cast<int>(c::kJointPeriods[j]);
    s_j.wobble = static_cast<int>(c::kJointWobble[j]);
    for (int k = 0; k < kMaxPeriods; ++k) s_j.period[static_cast<std::size_t>(k)] = c::kJointPeriod[kMaxPeriods * j + k];
    s_j.gravity_offset_rad = c::kJointGravityOffset[j];
    s_j.gravity_sign = c::kJointGravitySign[j];
    s_j.mass_kg = c::kJointMass[j];
    s_j.com_m = Vector3d(c::kJointCom[3 * j], c::kJointCom[3 * j + 1], c::kJointCom[3 * j + 2]);
    s_j.torque_scale_nm = c::kJointTorqueScale[j];
  }
  std::vector<ComplianceTerm> terms;
  for (std::size_t t = 0; t < c::kComplianceJoint.size(); ++t) {
    terms.push_back({static_cast<int>(c::kComplianceJoint[t]), static_cast<std::uint16_t>(c::kComplianceSet[t]), c::kComplianceTorque[t] != 0});
  }
  ChainStructure cs(n, js, terms);
  cs.set_gravity(Vector3d(c::kGravity[0], c::kGravity[1], c::kGravity[2]));
  const Eigen::Index np = static_cast<Eigen::Index>(c::kParameters.size());
  p.model = KinematicModel(cs, Eigen::Map<const Eigen::VectorXd>(c::kParameters.data(), np));
  p.nominal = KinematicModel(cs, Eigen::Map<const Eigen::VectorXd>(c::kNominalRegistered.data(), np));
  p.limits = {Eigen::Map<const Eigen::VectorXd>(c::kLowerLimits.data(), n), Eigen::Map<const Eigen::VectorXd>(c::kUpperLimits.data(), n)};
  p.reference = Eigen::Map<const Eigen::VectorXd>(c::kReferencePosture.data(), n);
  p.settings = s;
  if constexpr (c::kNetworkInput != 0) {
    static_assert(c::kHidden == ::pa10::kHidden, "compiled network's hidden size differs from PA10_MLP_HIDDEN");
    constexpr int in = c::kInputs;
    constexpr int RM = Eigen::RowMajor;
    const Eigen::Map<const Eigen::Matrix<double, ::pa10::kHidden, in, in == 1 ? Eigen::ColMajor : RM>> W1(c::kW1.data());
    const Eigen::Map<const Eigen::Matrix<double, ::pa10::kHidden, 1>> b1(c::kB1.data());
    const Eigen::Map<const Eigen::Matrix<double, n, ::pa10::kHidden, RM>> W2(c::kW2.data());
    const Eigen::Map<const Eigen::Matrix<double, n, 1>> b2(c::kB2.data()), om(c::kOutputMean.data()), os(c::kOutputScale.data());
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
