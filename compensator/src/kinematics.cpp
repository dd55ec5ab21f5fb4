#include "pa10/compensator/kinematics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pa10 {

namespace {
using Op = KinematicModel::Op;

Op constant(Op::Kind k, double v, int param) {
  Op o;
  o.kind = k;
  o.value = v;
  o.param = static_cast<std::int16_t>(param);
  o.c = std::cos(v);
  o.s = std::sin(v);
  return o;
}
Op motion(Op::Kind k, int joint, double offset, int param) {
  Op o = constant(k, offset, param);
  o.motion = true;
  o.joint = static_cast<std::int8_t>(joint);
  return o;
}

/// R <- R * R_axis(c, s) for the local x, y or z axis.
inline void rotate(Matrix3d& R, int axis, double c, double s) {
  const int i = (axis + 1) % 3, k = (axis + 2) % 3;
  const Vector3d a = R.col(i), b = R.col(k);
  R.col(i) = a * c + b * s;
  R.col(k) = b * c - a * s;
}
}  // namespace

KinematicModel::KinematicModel() : KinematicModel(ChainStructure(), ParamVector::Zero(ChainStructure().size())) {}

KinematicModel::KinematicModel(const ChainStructure& s, const ParamVector& p) : s_(s), p_(p) {
  if (p.size() != s.size()) {
    throw std::invalid_argument("parameter vector of size " + std::to_string(p.size()) + " for a chain of " +
                                std::to_string(s.size()) + " parameters");
  }
  auto add = [this](const Op& o) { ops_[static_cast<std::size_t>(nops_++)] = o; };
  link_at_op_.fill(-1);
  for (auto& C : wobble_coef_) C.setZero();
  // Base pose: Txyz then Rz(yaw) Ry(pitch) Rx(roll).
  add(constant(Op::kTx, p[0], 0));
  add(constant(Op::kTy, p[1], 1));
  add(constant(Op::kTz, p[2], 2));
  add(constant(Op::kRz, p[5], 5));
  add(constant(Op::kRy, p[4], 4));
  add(constant(Op::kRx, p[3], 3));
  for (int j = 0; j < s.joints(); ++j) {
    const JointStructure& js = s.joint(j);
    const int k = s.joint_offset(j);
    const bool prismatic = js.type == JointType::kPrismatic;
    // The wobble's six ops, just before the joint's motion (parameters.hpp).
    auto add_wobble = [&] {
      if (js.wobble == 0) return;
      static constexpr Op::Kind kinds[kWobbleComponents] = {Op::kTx, Op::kTy, Op::kTz, Op::kRx, Op::kRy, Op::kRz};
      for (int c = 0; c < kWobbleComponents; ++c) {
        Op o = constant(kinds[c], 0.0, s.wobble(j) + 2 * c);
        o.wobble = true;
        o.joint = static_cast<std::int8_t>(j);
        o.harmonics = static_cast<std::int8_t>(js.wobble);
        o.component = static_cast<std::int8_t>(c);
        auto& C = wobble_coef_[static_cast<std::size_t>(j)];
        for (int h = 0; h < js.wobble; ++h) {
          const int i = s.wobble(j) + 2 * kWobbleComponents * h + 2 * c;
          C(c, 2 * h) = p[i];
          C(c, 2 * h + 1) = p[i + 1];
          o.active = o.active || p[i] != 0.0 || p[i + 1] != 0.0;
        }
        wobble_active_ = wobble_active_ || o.active;
        add(o);
      }
    };
    switch (js.convention) {
      case Convention::kStandardDh:
      case Convention::kHayati:
        add_wobble();
        add(prismatic ? constant(Op::kRz, p[k], k) : motion(Op::kRz, j, p[k], k));
        add(prismatic ? motion(Op::kTz, j, p[k + 1], k + 1) : constant(Op::kTz, p[k + 1], k + 1));
        add(constant(Op::kTx, p[k + 2], k + 2));
        add(constant(Op::kRx, p[k + 3], k + 3));
        if (js.convention == Convention::kHayati) add(constant(Op::kRy, p[k + 4], k + 4));
        break;
      case Convention::kModifiedDh:
        add(constant(Op::kRx, p[k + 3], k + 3));
        add(constant(Op::kTx, p[k + 2], k + 2));
        add_wobble();
        add(prismatic ? constant(Op::kRz, p[k], k) : motion(Op::kRz, j, p[k], k));
        add(prismatic ? motion(Op::kTz, j, p[k + 1], k + 1) : constant(Op::kTz, p[k + 1], k + 1));
        break;
      case Convention::kPlacement: {
        add(constant(Op::kTx, p[k], k));
        add(constant(Op::kTy, p[k + 1], k + 1));
        add(constant(Op::kTz, p[k + 2], k + 2));
        add(constant(Op::kRz, p[k + 5], k + 5));
        add(constant(Op::kRy, p[k + 4], k + 4));
        add(constant(Op::kRx, p[k + 3], k + 3));
        add_wobble();
        const bool z = js.axis == Vector3d::UnitZ();
        add(motion(prismatic ? (z ? Op::kTz : Op::kTu) : (z ? Op::kRz : Op::kRu), j, 0.0, -1));
        break;
      }
    }
    if (j + 1 < s.joints()) link_at_op_[static_cast<std::size_t>(nops_)] = static_cast<std::int8_t>(j);  // (the last link: the flange frame)
  }
  reflector_ = p.segment<3>(s.reflector());
  dh_only_ = true;
  for (int j = 0; j < s.joints(); ++j) {
    const JointStructure& js = s.joint(j);
    if (js.convention != Convention::kStandardDh || js.type != JointType::kRevolute || js.wobble != 0) {
      dh_only_ = false;
      break;
    }
    const int k = s.joint_offset(j);
    dh_[static_cast<std::size_t>(j)] = DhJoint{p[k], p[k + 1], p[k + 2], std::cos(p[k + 3]), std::sin(p[k + 3])};
  }
  {
    Matrix3d R;
    Vector3d o;
    walk(JointVector::Zero(s.joints()), [this](int i, const Matrix3d& Rb, const Vector3d& ob) {
      if (i == kBaseOps) {
        base_R_ = Rb;
        base_o_ = ob;
      }
    }, R, o);
    if (nops_ == kBaseOps) {  // no joints: the base frame is the walk's end
      base_R_ = R;
      base_o_ = o;
    }
  }
  nongeometric_ = s.size() > s.geometric_size() && !p.tail(s.size() - s.geometric_size()).isZero(0.0);
}

void KinematicModel::wobble_at(int j, double a, Harmonics& h) const noexcept {
  h.joint = j;
  const int n = s_.joint(j).wobble;
  const double s1 = std::sin(a), c1 = std::cos(a);
  Eigen::Matrix<double, 2 * kMaxWobble, 1> b, db;
  b.setZero();
  db.setZero();
  double sk = s1, ck = c1;
  for (int k = 1; k <= n; ++k) {
    const std::size_t u = static_cast<std::size_t>(k - 1);
    h.s[u] = sk;
    h.c[u] = ck;
    b[2 * (k - 1)] = sk;
    b[2 * (k - 1) + 1] = ck;
    db[2 * (k - 1)] = k * ck;
    db[2 * (k - 1) + 1] = -k * sk;
    const double sn = sk * c1 + ck * s1, cn = ck * c1 - sk * s1;
    sk = sn;
    ck = cn;
  }
  const auto& C = wobble_coef_[static_cast<std::size_t>(j)];
  h.v.noalias() = C * b;
  h.dv.noalias() = C * db;
}

namespace {
/// sin and cos of an angle that is usually tiny (a wobble's): the series below 1e-3 rad (its
/// remainder < 1e-24, far below double rounding), the library beyond.
inline void small_sincos(double v, double& s, double& c) {
  if (std::abs(v) < 1e-3) {
    const double v2 = v * v;
    s = v * (1.0 - v2 / 6.0 * (1.0 - v2 / 20.0));
    c = 1.0 - v2 / 2.0 * (1.0 - v2 / 12.0 * (1.0 - v2 / 30.0));
  } else {
    s = std::sin(v);
    c = std::cos(v);
  }
}
}  // namespace

KinematicModel KinematicModel::chain_only() const {
  ParamVector p = p_;
  for (int j = 0; j < s_.joints(); ++j) {
    if (s_.gear(j) >= 0) p.segment(s_.gear(j), 2 * s_.joint(j).periods).setZero();
  }
  p.segment(s_.compliance(), s_.compliance_terms()).setZero();
  return KinematicModel(s_, p);
}

KinematicModel KinematicModel::geometric() const {
  ParamVector p = p_;
  p.tail(s_.size() - s_.geometric_size()).setZero();
  return KinematicModel(s_, p);
}

/// Walk the elementary transforms from the tracker frame to the flange; visit(op, R, o) is
/// called before each op with the frame it acts in (and, for an active wobble op, `*harmonics`
/// already its joint's).
template <class Visit>
void KinematicModel::walk(const JointVector& qe, Visit&& visit, Matrix3d& R, Vector3d& o, Harmonics* harmonics,
                          bool from_base) const noexcept {
  if (from_base) {
    R = base_R_;
    o = base_o_;
  } else {
    R.setIdentity();
    o.setZero();
  }
  Harmonics local;
  Harmonics& h = harmonics ? *harmonics : local;
  h.joint = -1;
  for (int i = from_base ? kBaseOps : 0; i < nops_; ++i) {
    const Op& op = ops_[static_cast<std::size_t>(i)];
    // (A joint's six wobble ops are consecutive: its harmonics once for them all.)
    if (op.wobble && op.active && h.joint != op.joint) wobble_at(op.joint, qe[op.joint], h);
    visit(i, R, o);
    if (op.wobble) {
      if (!op.active) continue;  // all its coefficients 0: the identity
      const double v = h.v[op.component];
      if (op.kind >= Op::kTx) {
        o += R.col(op.kind - Op::kTx) * v;
      } else {
        double sv, cv;
        small_sincos(v, sv, cv);
        rotate(R, op.kind - Op::kRx, cv, sv);
      }
      continue;
    }
    const double v = op.motion ? op.value + qe[op.joint] : op.value;
    switch (op.kind) {
      case Op::kRx:
      case Op::kRy:
      case Op::kRz:
        if (op.motion) {
          rotate(R, op.kind - Op::kRx, std::cos(v), std::sin(v));
        } else {
          rotate(R, op.kind - Op::kRx, op.c, op.s);
        }
        break;
      case Op::kTx:
      case Op::kTy:
      case Op::kTz: o += R.col(op.kind - Op::kTx) * v; break;
      case Op::kRu: R = R * Eigen::AngleAxisd(v, s_.joint(op.joint).axis).toRotationMatrix(); break;
      case Op::kTu: o += R * (s_.joint(op.joint).axis * v); break;
    }
  }
}

template <class Visit>
void KinematicModel::walk_dh(const JointVector& qe, Visit&& visit, Matrix3d& R, Vector3d& o) const noexcept {
  // The ops of a revolute standard-DH joint: Rz(theta + q) Tz(d) Tx(a) Rx(alpha).
  R = base_R_;
  o = base_o_;
  for (int j = 0; j < s_.joints(); ++j) {
    const DhJoint& d = dh_[static_cast<std::size_t>(j)];
    visit(j, R, o);
    const double v = d.theta + qe[j];
    rotate(R, 2, std::cos(v), std::sin(v));
    o += R.col(2) * d.d;
    o += R.col(0) * d.a;
    rotate(R, 0, d.ca, d.sa);
  }
}

namespace {
/// Direction (tracker frame) of the local axis an op acts along, given the frame before it.
inline Vector3d op_axis(const Op& op, const Matrix3d& R, const ChainStructure& s) {
  switch (op.kind) {
    case Op::kRx:
    case Op::kTx: return R.col(0);
    case Op::kRy:
    case Op::kTy: return R.col(1);
    case Op::kRz:
    case Op::kTz: return R.col(2);
    default: return R * s.joint(op.joint).axis;
  }
}
inline bool is_rotation(const Op& op) { return op.kind == Op::kRx || op.kind == Op::kRy || op.kind == Op::kRz || op.kind == Op::kRu; }
}  // namespace

template <class F>
void KinematicModel::for_each_harmonic(const JointVector& q, F&& f) const noexcept {
  for (int j = 0; j < s_.joints(); ++j) {
    const int g = s_.gear(j);
    if (g < 0) continue;
    const JointStructure& js = s_.joint(j);
    // Integer periods up to 8 (the usual 1 and 2 per turn) from one sincos of q by the
    // angle-sum recurrence; any other period by its own.
    const double s1 = std::sin(q[j]), c1 = std::cos(q[j]);
    for (int k = 0; k < js.periods; ++k) {
      const double w = js.period[static_cast<std::size_t>(k)];
      if (w == std::floor(w) && w >= 1 && w <= 8) {
        double sk = s1, ck = c1;
        for (int m = 1; m < static_cast<int>(w); ++m) {
          const double sn = sk * c1 + ck * s1;
          ck = ck * c1 - sk * s1;
          sk = sn;
        }
        f(g + 2 * k, j, w, sk, ck);
      } else {
        const double a = w * q[j];
        f(g + 2 * k, j, w, std::sin(a), std::cos(a));
      }
    }
  }
}

double KinematicModel::compliance_angle(int t, const JointVector& q) const noexcept {
  const ComplianceTerm& ct = s_.compliance_term(t);
  double a = 0;
  for (int l = 0; l < s_.joints(); ++l) {
    if (ct.set & (1u << l)) a += s_.joint(l).gravity_sign * q[l] + s_.joint(l).gravity_offset_rad;
  }
  return a;
}

double KinematicModel::compliance_factor(int t, const JointVector& q, const std::array<double, kMaxJoints>& tau) const noexcept {
  const ComplianceTerm& ct = s_.compliance_term(t);
  if (ct.torque) return tau[static_cast<std::size_t>(ct.joint)] / s_.joint(ct.joint).torque_scale_nm;
  return std::sin(compliance_angle(t, q));
}

void KinematicModel::mass_centres(const JointVector& q, std::array<Vector3d, kMaxJoints>& pc, std::array<Vector3d, kMaxJoints>& o,
                                  std::array<Vector3d, kMaxJoints>& z, Vector3d& g) const noexcept {
  const int n = s_.joints();
  g = s_.gravity();
  Matrix3d R;
  Vector3d t;
  walk(
      q,
      [&](int i, const Matrix3d& Rb, const Vector3d& ob) {
        const std::size_t u = static_cast<std::size_t>(i);
        if (i == kBaseOps) g = Rb * s_.gravity();  // the base frame: the frame after the base pose's ops
        const Op& op = ops_[u];
        if (op.motion) {
          z[static_cast<std::size_t>(op.joint)] = op_axis(op, Rb, s_);
          o[static_cast<std::size_t>(op.joint)] = ob;
        }
        if (link_at_op_[u] >= 0) pc[static_cast<std::size_t>(link_at_op_[u])] = ob + Rb * s_.joint(link_at_op_[u]).com_m;
      },
      R, t, nullptr, true);
  pc[static_cast<std::size_t>(n - 1)] = t + R * s_.joint(n - 1).com_m;
}

void KinematicModel::gravity_torques(const JointVector& q, std::array<double, kMaxJoints>& tau, JointMatrix* dtau) const noexcept {
  const int n = s_.joints();
  std::array<Vector3d, kMaxJoints> o, z, pc;
  Vector3d g;
  mass_centres(q, pc, o, z, g);
  // S_j = sum over the links l >= j of m_l (p_l - o_j) = W_j - M_j o_j (suffix sums W, M).
  std::array<Vector3d, kMaxJoints> W, S;
  std::array<double, kMaxJoints> M{};
  Vector3d w = Vector3d::Zero();
  double m = 0;
  for (int l = n - 1; l >= 0; --l) {
    const std::size_t u = static_cast<std::size_t>(l);
    w += s_.joint(l).mass_kg * pc[u];
    m += s_.joint(l).mass_kg;
    W[u] = w;
    M[u] = m;
    S[u] = W[u] - M[u] * o[u];
  }
  for (int j = 0; j < n; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    tau[u] = s_.joint(j).type == JointType::kRevolute ? z[u].dot(S[u].cross(g)) : 0.0;
  }
  if (!dtau) return;
  JointMatrix& D = *dtau;
  D.setZero(n, n);
  for (int j = 0; j < n; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    if (s_.joint(j).type != JointType::kRevolute) continue;
    for (int k = 0; k < n; ++k) {
      const std::size_t v = static_cast<std::size_t>(k);
      const bool rev = s_.joint(k).type == JointType::kRevolute;
      if (k > j) {
        // Joint k moves the links beyond it: d S_j = z_k x S_k (revolute) or M_k z_k (prismatic).
        const Vector3d dS = rev ? Vector3d(z[v].cross(S[v])) : Vector3d(M[v] * z[v]);
        D(j, k) = z[u].dot(dS.cross(g));
      } else if (rev) {
        // Joint k <= j turns joint j's axis and everything beyond it about z_k.
        D(j, k) = z[v].cross(z[u]).dot(S[u].cross(g)) + z[u].dot(z[v].cross(S[u]).cross(g));
      }  // a prismatic joint before j moves o_j with the links: S_j and z_j do not change
    }
  }
}

JointVector KinematicModel::joint_deflection(const JointVector& q) const noexcept {
  JointVector dq = JointVector::Zero(s_.joints());
  if (!nongeometric_) return dq;
  for_each_harmonic(q, [&](int g, int j, double, double sa, double ca) { dq[j] += p_[g] * sa + p_[g + 1] * ca; });
  std::array<double, kMaxJoints> tau{};
  if (s_.torque_compliance()) gravity_torques(q, tau);
  for (int t = 0; t < s_.compliance_terms(); ++t) {
    dq[s_.compliance_term(t).joint] += p_[s_.compliance() + t] * compliance_factor(t, q, tau);
  }
  return dq;
}

JointMatrix KinematicModel::deflection_jacobian(const JointVector& q) const noexcept {
  JointVector dq;
  JointMatrix D;
  deflection_and_jacobian(q, dq, D);
  return D;
}

void KinematicModel::deflection_and_jacobian(const JointVector& q, JointVector& dq, JointMatrix& D) const noexcept {
  const int n = s_.joints();
  dq.setZero(n);
  D.setZero(n, n);
  if (!nongeometric_) return;
  for_each_harmonic(q, [&](int g, int j, double w, double sa, double ca) {
    dq[j] += p_[g] * sa + p_[g + 1] * ca;
    D(j, j) += w * (p_[g] * ca - p_[g + 1] * sa);
  });
  std::array<double, kMaxJoints> tau{};
  JointMatrix dtau;
  if (s_.torque_compliance()) gravity_torques(q, tau, &dtau);  // one walk for both
  for (int t = 0; t < s_.compliance_terms(); ++t) {
    const ComplianceTerm& ct = s_.compliance_term(t);
    const double c = p_[s_.compliance() + t];
    if (ct.torque) {
      const double k = c / s_.joint(ct.joint).torque_scale_nm;
      dq[ct.joint] += k * tau[static_cast<std::size_t>(ct.joint)];
      D.row(ct.joint) += k * dtau.row(ct.joint);
      continue;
    }
    const double a = compliance_angle(t, q);
    dq[ct.joint] += c * std::sin(a);
    const double ca = c * std::cos(a);
    for (int l = 0; l < n; ++l) {
      if (ct.set & (1u << l)) D(ct.joint, l) += ca * s_.joint(l).gravity_sign;
    }
  }
}

Vector3d KinematicModel::position_of_effective(const JointVector& qe) const noexcept {
  Matrix3d R;
  Vector3d o;
  flange_pose(qe, R, o);
  return o + R * reflector_;
}

void KinematicModel::flange_pose(const JointVector& qe, Matrix3d& R, Vector3d& t) const noexcept {
  if (dh_only_) {
    walk_dh(qe, [](int, const Matrix3d&, const Vector3d&) {}, R, t);
    return;
  }
  walk(qe, [](int, const Matrix3d&, const Vector3d&) {}, R, t, nullptr, true);
}

void KinematicModel::axes_and_flange(const JointVector& qe, std::array<Vector3d, kMaxJoints>& origin,
                                     std::array<Vector3d, kMaxJoints>& axis, Matrix3d& R, Vector3d& o) const noexcept {
  if (dh_only_) {
    walk_dh(
        qe,
        [&](int j, const Matrix3d& Rb, const Vector3d& ob) {
          axis[static_cast<std::size_t>(j)] = Rb.col(2);
          origin[static_cast<std::size_t>(j)] = ob;
        },
        R, o);
    return;
  }
  walk(
      qe,
      [&](int i, const Matrix3d& Rb, const Vector3d& ob) {
        const Op& op = ops_[static_cast<std::size_t>(i)];
        if (!op.motion) return;
        axis[static_cast<std::size_t>(op.joint)] = op_axis(op, Rb, s_);
        origin[static_cast<std::size_t>(op.joint)] = ob;
      },
      R, o, nullptr, true);
}

void KinematicModel::joint_axes(const JointVector& qe, std::array<Vector3d, kMaxJoints>& origin,
                                std::array<Vector3d, kMaxJoints>& axis) const noexcept {
  Matrix3d R;
  Vector3d o;
  axes_and_flange(qe, origin, axis, R, o);
}

Vector3d KinematicModel::position(const JointVector& q) const noexcept {
  if (nongeometric_) return position_of_effective(q + joint_deflection(q));
  return position_of_effective(q);
}

void KinematicModel::position_and_jacobian(const JointVector& q, Vector3d& p, JointJacobian& J) const noexcept {
  const int n = s_.joints();
  std::array<Vector3d, kMaxJoints> origin, axis;
  Matrix3d R;
  Vector3d o;
  JointVector dq;
  JointMatrix D;
  if (nongeometric_) deflection_and_jacobian(q, dq, D);
  const JointVector qe = nongeometric_ ? JointVector(q + dq) : q;
  // The wobble's ops turn with their joint's angle too. Their share of joint j's column is
  // sum dv (a x (p - o)) over the rotations + sum dv a over the translations (a, o the op's axis
  // and point, dv its value's derivative), = A_j x p - B_j + T_j summed on the way out.
  std::array<Vector3d, kMaxJoints> A, B, T;
  if (!wobble_active_) {
    axes_and_flange(qe, origin, axis, R, o);
  } else {
    for (int j = 0; j < n; ++j) {
      A[static_cast<std::size_t>(j)].setZero();
      B[static_cast<std::size_t>(j)].setZero();
      T[static_cast<std::size_t>(j)].setZero();
    }
    Harmonics h;
    walk(
        qe,
        [&](int i, const Matrix3d& Rb, const Vector3d& ob) {
          const Op& op = ops_[static_cast<std::size_t>(i)];
          const std::size_t u = static_cast<std::size_t>(op.joint);
          if (op.motion) {
            axis[u] = op_axis(op, Rb, s_);
            origin[u] = ob;
          } else if (op.wobble && op.active) {
            const Vector3d a = h.dv[op.component] * op_axis(op, Rb, s_);
            if (is_rotation(op)) {
              A[u] += a;
              B[u] += a.cross(ob);
            } else {
              T[u] += a;
            }
          }
        },
        R, o, &h, true);
  }
  p = o + R * reflector_;
  J.resize(3, n);
  for (int j = 0; j < n; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    if (s_.joint(j).type == JointType::kPrismatic) {
      J.col(j) = axis[u];
    } else {
      J.col(j) = axis[u].cross(p - origin[u]);
    }
  }
  if (wobble_active_) {
    for (int j = 0; j < n; ++j) {
      const std::size_t u = static_cast<std::size_t>(j);
      if (s_.joint(j).wobble > 0) J.col(j) += A[u].cross(p) - B[u] + T[u];
    }
  }
  if (nongeometric_) J = J + J * D;
}

void KinematicModel::zero_locked(JointJacobian& J) const noexcept {
  for (int j = 0; j < s_.joints(); ++j) {
    if (s_.joint(j).locked) J.col(j).setZero();
  }
}

void KinematicModel::parameter_jacobian(const JointVector& q, Vector3d& p, ParamJacobian& J) const noexcept {
  // Every parameter is one elementary op: a rotation about (or translation along) a known axis
  // through a known point; record them on the way out, form the columns at the tip.
  std::array<Vector3d, kMaxOps> axis, origin;
  Matrix3d R;
  Vector3d o;
  const JointVector qe = q + joint_deflection(q);
  walk(
      qe,
      [&](int i, const Matrix3d& Rb, const Vector3d& ob) {
        axis[static_cast<std::size_t>(i)] = op_axis(ops_[static_cast<std::size_t>(i)], Rb, s_);
        origin[static_cast<std::size_t>(i)] = ob;
      },
      R, o);
  p = o + R * reflector_;
  J.setZero(3, s_.size());
  std::array<Vector3d, kMaxJoints> jt;
  for (auto& v : jt) v.setZero();
  Harmonics h;
  for (int i = 0; i < nops_; ++i) {
    const Op& op = ops_[static_cast<std::size_t>(i)];
    const std::size_t u = static_cast<std::size_t>(i);
    const Vector3d col = is_rotation(op) ? Vector3d(axis[u].cross(p - origin[u])) : axis[u];
    if (op.wobble) {
      // Harmonic k's coefficients multiply sin(k qe), cos(k qe); the value's change with the
      // angle belongs to the joint's own column (what a transmission or compliance term moves).
      if (h.joint != op.joint) wobble_at(op.joint, qe[op.joint], h);
      for (int k = 1; k <= op.harmonics; ++k) {
        const int c = op.param + 2 * kWobbleComponents * (k - 1);
        J.col(c) = col * h.s[static_cast<std::size_t>(k - 1)];
        J.col(c + 1) = col * h.c[static_cast<std::size_t>(k - 1)];
      }
      const double dv = h.dv[op.component];
      jt[static_cast<std::size_t>(op.joint)] += dv * col;
      continue;
    }
    if (op.param >= 0) J.col(op.param) = col;
    if (op.motion) jt[static_cast<std::size_t>(op.joint)] += col;
  }
  J.block<3, 3>(0, s_.reflector()) = R;
  // Transmission sinusoids and compliance act through the joint variable.
  for_each_harmonic(q, [&](int g, int j, double, double sa, double ca) {
    J.col(g) = jt[static_cast<std::size_t>(j)] * sa;
    J.col(g + 1) = jt[static_cast<std::size_t>(j)] * ca;
  });
  std::array<double, kMaxJoints> tau{};
  if (s_.torque_compliance()) gravity_torques(q, tau);
  for (int t = 0; t < s_.compliance_terms(); ++t) {
    J.col(s_.compliance() + t) = jt[static_cast<std::size_t>(s_.compliance_term(t).joint)] * compliance_factor(t, q, tau);
  }
}

}  // namespace pa10
