#pragma once
/// @file parameters.hpp
/// The paper's parameter vector as a named, ordered set (frames and units: frames.hpp).
///
/// Layout (68 entries):
///  -  0.. 5  base pose `T_tracker_base`: x, y, z [m], roll, pitch, yaw [rad]
///  -  6..33  DH of joint i (i = 1..7), four each: theta offset [rad], d [m], a [m], alpha [rad]
///  - 34..36  reflector offset in the flange frame: x, y, z [m]
///  - 37..64  gear transmission error of joint i (Eq. 2), four each, in linear form:
///            dq_i = g1s sin(q_i) + g1c cos(q_i) + g2s sin(2 q_i) + g2c cos(2 q_i)   [rad]
///            which is the paper's P1 sin(q + phi1) + P2 sin(2q + phi2) with
///            P1 = hypot(g1s, g1c), phi1 = atan2(g1c, g1s) (same for the second harmonic).
///            The linear form is used because the amplitude/phase form is singular at P = 0
///            (phi has no effect), which would break both LM and the identifiability analysis.
///  - 65..67  compliance of joints 2 and 4 (Eq. 3-4) under gravity, [rad]:
///            dq_2 = c1 sin(q_2) + c2 sin(q_2 + q_4),   dq_4 = c3 sin(q_2 + q_4)
///  The first 37 are the geometric model; all 68 form the Method I model.
#include <Eigen/Core>

#include <array>
#include <bitset>
#include <string>
#include <string_view>

namespace pa10 {

inline constexpr int kNumJoints = 7;
inline constexpr int kNumGeometricParams = 37;
inline constexpr int kNumParams = 68;

using Vector3d = Eigen::Matrix<double, 3, 1>;
using Vector7d = Eigen::Matrix<double, kNumJoints, 1>;
using ParamVector = Eigen::Matrix<double, kNumParams, 1>;
using ParamMask = std::bitset<kNumParams>;

namespace param {
inline constexpr int kBaseX = 0, kBaseY = 1, kBaseZ = 2, kBaseRoll = 3, kBasePitch = 4,
                     kBaseYaw = 5;
enum DhField : int { kTheta = 0, kD = 1, kA = 2, kAlpha = 3 };
/// Index of a DH parameter of joint `joint` (0-based).
constexpr int dh(int joint, DhField field) { return 6 + 4 * joint + field; }
inline constexpr int kReflector = 34;  ///< x at 34, y at 35, z at 36
enum GearField : int { kG1s = 0, kG1c = 1, kG2s = 2, kG2c = 3 };
constexpr int gear(int joint, GearField field) { return 37 + 4 * joint + field; }
inline constexpr int kCompliance = 65;  ///< c1 at 65, c2 at 66, c3 at 67
}  // namespace param

enum class ParamUnit { kMetre, kRadian };

struct ParamInfo {
  std::string name;  ///< e.g. "base_x", "j3_d", "j5_g1s", "c2"
  ParamUnit unit;
  bool geometric;  ///< among the first 37
};

/// Name, unit and group of every parameter, in vector order.
const std::array<ParamInfo, kNumParams>& parameter_table();

/// Index of a parameter by name, or -1.
int parameter_index(std::string_view name);

/// Mask of the first 37 (geometric) parameters.
ParamMask geometric_mask();
/// Mask of all 68 parameters (Method I).
ParamMask method1_mask();

/// Unit string as used in files: "m" or "rad".
std::string_view unit_name(ParamUnit u);

}  // namespace pa10
