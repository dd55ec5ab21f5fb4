#pragma once
/// @file parameters.hpp
/// The kinematic model's structure (what joints, which parameters, in which order) as data,
/// separate from its values (Pinocchio's Model/Data split; frames and units: frames.hpp).
///
/// A chain has N joints, 1 <= N <= kMaxJoints, each revolute or prismatic, or locked (an
/// external axis held still: kept in the chain, its variable not driven). Each joint's link
/// transform is written in one convention (docs/robot-description.md has the formulas):
///  - standard DH:  T = Rz(q + theta) Tz(d) Tx(a) Rx(alpha)                 (theta, d, a, alpha)
///  - modified DH:  T = Rx(alpha) Tx(a) Rz(q + theta) Tz(d)       (Craig)   (theta, d, a, alpha)
///  - Hayati:       T = Rz(q + theta) Tz(d) Tx(a) Rx(alpha) Ry(beta)        (theta, d, a, alpha, beta)
///                  for (nearly) parallel consecutive axes, where a tilt of one axis against the
///                  next has no DH parameter (beta is that tilt; d is then unidentifiable and the
///                  identifiability analysis fixes it at its nominal value);
///  - placement:    T = Txyz(x, y, z) Rz(yaw) Ry(pitch) Rx(roll) M_axis(q)  (x, y, z, roll, pitch, yaw)
///                  the URDF joint origin, motion about / along a fixed unit axis.
/// For a prismatic joint q adds to d (DH forms) or moves along the axis (placement).
///
/// Parameter vector layout (what `ChainStructure` indexes):
///  - base pose `T_tracker_base`: x, y, z [m], roll, pitch, yaw [rad] (6)
///  - per joint, base to tip, its convention's geometric parameters (4, 5 or 6)
///  - reflector offset in the flange frame: x, y, z [m] (3)              -- the geometric model ends here
///  - per driven joint, the transmission sinusoids of its periods k (default k = 1, 2 per turn):
///            dq_j += g{k}s sin(k q_j) + g{k}c cos(k q_j)     [rad, or m for a prismatic joint]
///            (linear form: the amplitude/phase form is singular at amplitude 0)
///  - gravity compliance terms c1.. (Eq. 3-4 of the paper, generalised): term t acts on joint
///    j_t with the sine of the summed inclination of a set of pitch joints,
///            dq_{j_t} += c_t sin(sum_{l in S_t} (s_l q_l + phi_l))
///    (s_l = -1 for an axis anti-parallel to the first compliant one, else +1)
///    For a compliance list (j_1 < ... < j_k) joint j_i gets one term per segment beyond it,
///    S = {j_1 .. j_m} for m = i..k. The PA10 (joints 2, 4): c1 sin q2 + c2 sin(q2 + q4) on
///    joint 2, c3 sin(q2 + q4) on joint 4: the paper's 68 parameters (robots/pa10-7c.yaml).
///  - per revolute joint with a wobble of order W > 0 (JointStructure::wobble), the joint axis's
///    placement as a Fourier series of its own angle: a small transform just before the joint's
///    motion (in the frame the joint turns in; for the DH forms the frame Rz(q + theta) acts in),
///            W(q) = Txyz(e_x, e_y, e_z) Rx(e_rx) Ry(e_ry) Rz(e_rz),
///            e_c(q) = sum_{k=1..W} w{k}s_c sin(k q) + w{k}c_c cos(k q)    [m; rad]
///    12 per harmonic, in the order k, then x y z rx ry rz, then s c ("j2_w1s_x", "j2_w1c_x", ...).
///    The general form of the transmission sinusoids: e_rz at an integer period is one of them
///    (the identifiability analysis fixes the duplicate), and the order 0 term is the joint's
///    geometric placement. Evaluated at the joint's effective angle.
#include <Eigen/Core>

#include <array>
#include <bitset>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace pa10 {

inline constexpr int kMaxJoints = 8;
inline constexpr int kMaxPeriods = 3;     ///< transmission sinusoid periods per joint
inline constexpr int kMaxCompliance = 16; ///< compliance terms
inline constexpr int kMaxWobble = 4;      ///< wobble harmonics of one joint
inline constexpr int kMaxWobbleHarmonics = 12;  ///< wobble harmonics of a whole chain (12 parameters each)
inline constexpr int kWobbleComponents = 6;     ///< x y z rx ry rz
inline constexpr int kMaxParams =
    6 + 6 * kMaxJoints + 3 + 2 * kMaxPeriods * kMaxJoints + kMaxCompliance + 2 * kWobbleComponents * kMaxWobbleHarmonics;

using Vector3d = Eigen::Matrix<double, 3, 1>;
/// Joint vector of any supported arm: runtime size N, storage fixed (no allocation).
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
/// Parameter vector of any supported chain: runtime size, storage fixed.
using ParamVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxParams, 1>;
using ParamMask = std::bitset<kMaxParams>;

enum class JointType : std::uint8_t { kRevolute = 0, kPrismatic = 1 };
enum class Convention : std::uint8_t { kStandardDh = 0, kModifiedDh = 1, kHayati = 2, kPlacement = 3 };
std::string_view to_string(JointType t);
std::string_view to_string(Convention c);
/// Number of geometric parameters a joint of this convention has (4, 5 or 6).
int geometric_count(Convention c);
/// Names of a convention's geometric parameters in layout order ("theta", "d", ...).
const std::vector<std::string_view>& geometric_fields(Convention c);

enum class ParamUnit { kMetre, kRadian };

struct ParamInfo {
  std::string name;  ///< e.g. "base_x", "j3_d", "j5_g1s", "c2"
  ParamUnit unit;
  bool geometric;    ///< part of the geometric model (base, joints, reflector)
};

struct JointStructure {
  JointType type = JointType::kRevolute;
  Convention convention = Convention::kStandardDh;
  bool locked = false;               ///< held still: not driven, no non-geometric terms
  double locked_value = 0.0;         ///< its variable [rad or m] when locked
  Vector3d axis = Vector3d::UnitZ(); ///< placement convention: motion axis in the joint frame (unit)
  int periods = 2;                   ///< transmission sinusoids (0..kMaxPeriods)
  int wobble = 0;                    ///< axis wobble harmonics (0 = off .. kMaxWobble; revolute, driven)
  std::array<double, kMaxPeriods> period{1.0, 2.0, 0.0};  ///< cycles per joint turn
  double gravity_offset_rad = 0.0;   ///< phi: the joint's share of a segment's inclination at q = 0
  /// +1, or -1 when this joint's axis is anti-parallel to the first compliant joint's (its q then
  /// tilts the segment the other way); RobotDescription::structure() sets it from the chain.
  double gravity_sign = 1.0;
  /// The link after this joint (the frame its elementary transforms end in): mass [kg] and centre
  /// of mass in that frame [m]. Where a description gives masses, compliance is the torque form.
  double mass_kg = 0.0;
  Vector3d com_m = Vector3d::Zero();
  /// Torque form: the gravity torque [N m] this joint's compliance coefficient is scaled by
  /// (RobotDescription::structure(): |g| times the sum of m_l |p_l - o_j| over the links beyond,
  /// at the zero posture), so that the coefficient is the deflection at about full torque [rad].
  double torque_scale_nm = 0.0;
};

struct ComplianceTerm {
  int joint = 0;            ///< 0-based joint the deflection acts on
  std::uint16_t set = 0;    ///< segment form: bit l: q_l (+ phi_l) in the summed inclination
  /// Torque form: the deflection is c tau_j(q) / torque_scale_nm, tau_j the gravity torque of
  /// the links beyond joint j about its axis (their masses and centres of mass); `set` is 0.
  bool torque = false;
};

/// The structure of a chain: joints, conventions, non-geometric terms, and the parameter layout
/// they imply. Fixed-size, copyable, no allocation (it lives inside the hot path's model).
class ChainStructure {
 public:
  ChainStructure() = default;
  /// Validate and compute the layout. Throws std::invalid_argument naming the joint.
  ChainStructure(int joints, const std::array<JointStructure, kMaxJoints>& j,
                 const std::vector<ComplianceTerm>& compliance);
  /// The compliance terms of a list of (0-based, increasing) compliant joints (rule above).
  static std::vector<ComplianceTerm> compliance_terms(const std::vector<int>& joints);
  /// The torque form's terms: one per compliant joint.
  static std::vector<ComplianceTerm> torque_compliance_terms(const std::vector<int>& joints);
  /// Gravity in the base frame [m/s^2] (the torque form), default (0, 0, -9.81).
  const Vector3d& gravity() const { return gravity_; }
  void set_gravity(const Vector3d& g) { gravity_ = g; }
  /// Some compliance term is of the torque form.
  bool torque_compliance() const {
    for (int t = 0; t < nc_; ++t) {
      if (c_[static_cast<std::size_t>(t)].torque) return true;
    }
    return false;
  }

  int joints() const { return n_; }
  int driven_joints() const;
  const JointStructure& joint(int j) const { return j_[static_cast<std::size_t>(j)]; }
  int size() const { return size_; }                ///< all parameters
  int geometric_size() const { return reflector_ + 3; }
  int base(int k) const { return k; }               ///< x y z roll pitch yaw: 0..5
  int joint_offset(int j) const { return joint_[static_cast<std::size_t>(j)]; }
  /// Index of field `f` (0-based in geometric_fields(convention)) of joint j.
  int joint_param(int j, int f) const { return joint_[static_cast<std::size_t>(j)] + f; }
  /// Index of a named field of joint j ("theta", "d", "a", "alpha", "beta", "x", ..), or -1.
  int joint_param(int j, std::string_view field) const;
  int reflector() const { return reflector_; }      ///< x at reflector(), y, z after
  /// First transmission parameter of joint j (s, c for each period in order), -1 for none.
  int gear(int j) const { return gear_[static_cast<std::size_t>(j)]; }
  /// First wobble parameter of joint j, -1 for none; harmonic k (1-based), component c (x y z
  /// rx ry rz: 0..5), sine (0) or cosine (1): wobble(j) + 12 (k - 1) + 2 c + cs.
  int wobble(int j) const { return wobble_[static_cast<std::size_t>(j)]; }
  bool has_wobble() const { return wobble_harmonics() > 0; }
  int wobble_harmonics() const;  ///< summed over the joints
  int compliance() const { return compliance_; }    ///< first compliance parameter
  int compliance_terms() const { return nc_; }
  const ComplianceTerm& compliance_term(int t) const { return c_[static_cast<std::size_t>(t)]; }

  /// Name, unit and group of every parameter, in vector order.
  std::vector<ParamInfo> parameter_table() const;
  /// Index of a parameter by name, or -1.
  int parameter_index(std::string_view name) const;
  ParamMask geometric_mask() const;  ///< the geometric model
  ParamMask full_mask() const;       ///< geometric + non-geometric (Method I)

  bool operator==(const ChainStructure& o) const;
  bool operator!=(const ChainStructure& o) const { return !(*this == o); }

 private:
  void layout();
  int n_ = 0;
  std::array<JointStructure, kMaxJoints> j_{};
  std::array<ComplianceTerm, kMaxCompliance> c_{};
  int nc_ = 0;
  std::array<int, kMaxJoints> joint_{}, gear_{}, wobble_{};
  int reflector_ = 6, compliance_ = 9, size_ = 9;
  Vector3d gravity_ = Vector3d(0, 0, -9.81);
};

/// Unit string as used in files: "m" or "rad".
std::string_view unit_name(ParamUnit u);

}  // namespace pa10
