#pragma once
/// @file kinematics.hpp
/// Forward kinematics of the reflector in the tracker frame, joint and parameter Jacobians, for
/// any chain of parameters.hpp (N joints, each in its own convention).
/// Everything here is fixed-size and allocation-free (tests/test_allocations.cpp proves it).
/// Frames and units: frames.hpp. Parameter layout: parameters.hpp.
#include "pa10/compensator/parameters.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>

namespace pa10 {

using Matrix3d = Eigen::Matrix<double, 3, 3>;
/// d position / d joints: 3 x N.
using JointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints>;
/// d position / d parameters: 3 x (structure size).
using ParamJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxParams>;
using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;

/// Rotation of a pose: R = Rz(yaw) * Ry(pitch) * Rx(roll).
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

/// The kinematic model: a chain structure and its parameter vector, with the quantities the hot
/// path needs precomputed (the chain as a list of elementary transforms, see kinematics.cpp).
/// Read-only after construction (build it once, share it).
class KinematicModel {
 public:
  /// The empty chain (no joints): a placeholder until a description's model is assigned.
  KinematicModel();
  /// Throws std::invalid_argument if p's size is not the structure's.
  KinematicModel(const ChainStructure& s, const ParamVector& p);

  const ChainStructure& structure() const { return s_; }
  const ParamVector& parameters() const { return p_; }
  int joints() const { return s_.joints(); }
  /// True if any non-geometric (Method I) parameter is non-zero.
  bool has_nongeometric() const { return nongeometric_; }
  /// This model with its non-geometric parameters set to 0.
  KinematicModel geometric() const;
  /// This model with its joint deflection (transmission sinusoids, compliance) set to 0: the
  /// chain alone, its joints' wobble kept (what position_of_effective evaluates).
  KinematicModel chain_only() const;

  /// Reflector position in the tracker frame [m].
  Vector3d position(const JointVector& q) const noexcept;
  /// Position and the 3xN Jacobian d p / d q (including d(dq)/dq of the non-geometric terms).
  void position_and_jacobian(const JointVector& q, Vector3d& p, JointJacobian& J) const noexcept;
  /// Zero the columns of the locked joints (solvers that must not move them).
  void zero_locked(JointJacobian& J) const noexcept;
  /// Position and the 3 x size() Jacobian d p / d parameters.
  void parameter_jacobian(const JointVector& q, Vector3d& p, ParamJacobian& J) const noexcept;
  /// The non-geometric joint deflection dq(q) (transmission sinusoids and compliance).
  JointVector joint_deflection(const JointVector& q) const noexcept;
  /// d(dq)/dq (N x N).
  JointMatrix deflection_jacobian(const JointVector& q) const noexcept;
  /// Position for joint values that already include every deflection (the geometric chain).
  Vector3d position_of_effective(const JointVector& q_effective) const noexcept;
  /// The flange pose in the tracker frame for effective joint values (geometric chain).
  void flange_pose(const JointVector& q_effective, Matrix3d& R, Vector3d& t) const noexcept;
  /// Joint j's axis point and direction in the tracker frame at effective joint values.
  void joint_axes(const JointVector& q_effective, std::array<Vector3d, kMaxJoints>& origin,
                  std::array<Vector3d, kMaxJoints>& axis) const noexcept;
  /// The gravity torque about every revolute joint's axis of the links beyond it [N m] at q
  /// (their masses and centres of mass, JointStructure; gravity from the structure, in the base
  /// frame), the torque that deflects a compliant joint; 0 for a prismatic joint. `dtau`
  /// (optional) gets d tau / d q (N x N).
  void gravity_torques(const JointVector& q, std::array<double, kMaxJoints>& tau, JointMatrix* dtau = nullptr) const noexcept;
  /// Each link's centre of mass `com`, each joint's axis point `origin` and direction `axis`,
  /// and gravity `g`, all in the tracker frame at q (geometric chain).
  void mass_centres(const JointVector& q, std::array<Vector3d, kMaxJoints>& com, std::array<Vector3d, kMaxJoints>& origin,
                    std::array<Vector3d, kMaxJoints>& axis, Vector3d& g) const noexcept;

  /// One elementary transform of the chain (public for the tests and exports).
  struct Op {
    enum Kind : std::uint8_t { kRx, kRy, kRz, kTx, kTy, kTz, kRu, kTu } kind = kRx;
    bool motion = false;  ///< carries joint `joint`'s variable (added to value)
    std::int8_t joint = -1;
    std::int16_t param = -1;  ///< parameter whose value it is, or -1 (a constant or the motion alone)
    double value = 0;         ///< the angle or length (for motion: the offset added to q)
    double c = 1, s = 0;      ///< cos, sin of a constant rotation
    /// A wobble component of joint `joint` (parameters.hpp): its value is the Fourier series of
    /// the joint's effective angle whose harmonic k's sine coefficient is parameter
    /// param + 12 (k - 1) (its cosine's the next); `harmonics` of them.
    bool wobble = false;
    std::int8_t harmonics = 0;
    bool active = false;  ///< a wobble op with some coefficient non-zero (else the walk skips it)
    std::int8_t component = 0;  ///< a wobble op's component: x y z rx ry rz (0..5)
  };
  /// One joint's wobble at an angle a: sin(k a), cos(k a) for k = 1..n (one sincos and the
  /// angle-sum recurrence), the six components' values and their derivatives in a.
  struct Harmonics {
    int joint = -1;
    std::array<double, kMaxWobble> s{}, c{};
    Eigen::Matrix<double, kWobbleComponents, 1> v, dv;
  };
  /// Joint j's harmonics and wobble at angle a (into h).
  void wobble_at(int j, double a, Harmonics& h) const noexcept;
  int op_count() const { return nops_; }
  const Op& op(int i) const { return ops_[static_cast<std::size_t>(i)]; }

 private:
  /// The walk of the elementary transforms (kinematics.cpp); `from_base`: start at the base
  /// frame kept by the constructor, skipping (and not visiting) the base pose's ops.
  template <class Visit>
  void walk(const JointVector& qe, Visit&& visit, Matrix3d& R, Vector3d& o, Harmonics* harmonics = nullptr,
            bool from_base = false) const noexcept;
  /// f(first parameter (its s; its c follows), joint, cycles per turn, sin, cos) for every
  /// transmission harmonic of every driven joint at q.
  template <class F>
  void for_each_harmonic(const JointVector& q, F&& f) const noexcept;
  /// The summed inclination of compliance term t at q (parameters.hpp).
  double compliance_angle(int t, const JointVector& q) const noexcept;
  /// What compliance term t's coefficient multiplies at q: sin of its inclination (segment form)
  /// or tau_j / torque_scale (torque form; `tau` from gravity_torques).
  double compliance_factor(int t, const JointVector& q, const std::array<double, kMaxJoints>& tau) const noexcept;
  /// dq(q) and d(dq)/dq in one pass (one gravity-torque walk for both).
  void deflection_and_jacobian(const JointVector& q, JointVector& dq, JointMatrix& D) const noexcept;
  void axes_and_flange(const JointVector& qe, std::array<Vector3d, kMaxJoints>& origin, std::array<Vector3d, kMaxJoints>& axis,
                       Matrix3d& R, Vector3d& o) const noexcept;
  /// The walk from the base for a chain of revolute standard-DH joints without wobble (most
  /// arms): the same arithmetic in the same order as the ops' walk (a test compares them bit for
  /// bit), without their dispatch. visit(j, R, o) before joint j's rotation.
  template <class Visit>
  void walk_dh(const JointVector& qe, Visit&& visit, Matrix3d& R, Vector3d& o) const noexcept;

  ChainStructure s_;
  ParamVector p_;
  static constexpr int kMaxOps = 6 + (7 + kWobbleComponents) * kMaxJoints;
  std::array<Op, kMaxOps> ops_{};
  /// Per joint, its wobble coefficients as a matrix: row = component, columns s1 c1 s2 c2 ...
  std::array<Eigen::Matrix<double, kWobbleComponents, 2 * kMaxWobble>, kMaxJoints> wobble_coef_{};
  /// link_at_op_[i] = l: the frame before op i is link l's (the end of joint l's transforms); -1 else.
  std::array<std::int8_t, kMaxOps> link_at_op_{};
  int nops_ = 0;
  static constexpr int kBaseOps = 6;  ///< the base pose's ops, first in ops_
  /// The frame after the base pose's ops (tracker <- base), the same arithmetic as the walk's.
  Matrix3d base_R_ = Matrix3d::Identity();
  Vector3d base_o_ = Vector3d::Zero();
  /// Per joint of a revolute standard-DH chain: theta offset, d, a, cos and sin of alpha.
  struct DhJoint {
    double theta = 0, d = 0, a = 0, ca = 1, sa = 0;
  };
  std::array<DhJoint, kMaxJoints> dh_{};
  bool dh_only_ = false;  ///< every joint revolute standard DH without wobble: walk_dh serves
  Vector3d reflector_ = Vector3d::Zero();
  bool nongeometric_ = false;
  bool wobble_active_ = false;  ///< some wobble coefficient is non-zero
};

}  // namespace pa10
