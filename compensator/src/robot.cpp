#include "pa10/compensator/robot.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace pa10 {

ChainStructure RobotDescription::structure() const {
  if (joints.empty() || joints.size() > static_cast<std::size_t>(kMaxJoints)) {
    throw std::invalid_argument("a robot has 1 to " + std::to_string(kMaxJoints) + " joints, not " +
                                std::to_string(joints.size()));
  }
  std::array<JointStructure, kMaxJoints> js{};
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const JointDescription& d = joints[j];
    JointStructure& s = js[j];
    s.type = d.type;
    s.convention = d.convention;
    s.locked = d.locked;
    s.locked_value = d.locked_value;
    s.axis = d.axis;
    s.gravity_offset_rad = d.gravity_offset_rad;
    if (d.periods.size() > static_cast<std::size_t>(kMaxPeriods)) {
      throw std::invalid_argument("joint " + std::to_string(j + 1) + ": at most " + std::to_string(kMaxPeriods) +
                                  " transmission periods");
    }
    s.periods = static_cast<int>(d.periods.size());
    for (std::size_t k = 0; k < d.periods.size(); ++k) s.period[k] = d.periods[k];
    s.wobble = d.wobble;
    s.mass_kg = d.mass_kg;
    s.com_m = d.com_m;
  }
  if (has_masses()) {
    // The torque form: one coefficient per compliant joint, scaled by |g| sum m_l |p_l - o_j| over
    // the links beyond it at the zero posture (the coefficient is then about the deflection at
    // full torque, as the segment form's).
    ChainStructure geometric_only(joint_count(), js, {});
    geometric_only.set_gravity(gravity_base);
    const KinematicModel m(geometric_only, nominal_parameters_of(geometric_only));
    JointVector q = JointVector::Zero(joint_count());
    for (int j = 0; j < joint_count(); ++j) {
      if (joints[static_cast<std::size_t>(j)].locked) q[j] = joints[static_cast<std::size_t>(j)].locked_value;
    }
    std::array<Vector3d, kMaxJoints> origin, axis, com;
    Vector3d g;
    m.mass_centres(q, com, origin, axis, g);
    for (int j : compliance) {
      double s = 0;
      for (int l = j; l < joint_count(); ++l) {
        s += joints[static_cast<std::size_t>(l)].mass_kg * (com[static_cast<std::size_t>(l)] - origin[static_cast<std::size_t>(j)]).norm();
      }
      js[static_cast<std::size_t>(j)].torque_scale_nm = gravity_base.norm() * s;
      if (!(js[static_cast<std::size_t>(j)].torque_scale_nm > 0)) {
        throw std::invalid_argument("compliance on joint " + std::to_string(j + 1) + ": no link mass beyond it (give `mass` and `com` of the links it carries)");
      }
    }
    ChainStructure s(joint_count(), js, ChainStructure::torque_compliance_terms(compliance));
    s.set_gravity(gravity_base);
    return s;
  }
  const auto terms = ChainStructure::compliance_terms(compliance);
  if (compliance.size() < 2) return ChainStructure(joint_count(), js, terms);
  // The signs of the summed inclination: a compliant joint whose axis is anti-parallel to the
  // first compliant joint's (as the Motoman's U against its L) tilts its segment the other way.
  // Parallel axes stay parallel whatever the joints between them do; read them at q = 0.
  const ChainStructure prelim(joint_count(), js, terms);
  const KinematicModel m(prelim, nominal_parameters_of(prelim));
  std::array<Vector3d, kMaxJoints> origin, axis;
  JointVector q = JointVector::Zero(joint_count());
  for (int j = 0; j < joint_count(); ++j) {
    if (joints[static_cast<std::size_t>(j)].locked) q[j] = joints[static_cast<std::size_t>(j)].locked_value;
  }
  m.joint_axes(q, origin, axis);
  const Vector3d& first = axis[static_cast<std::size_t>(compliance.front())];
  for (int j : compliance) js[static_cast<std::size_t>(j)].gravity_sign = axis[static_cast<std::size_t>(j)].dot(first) < 0 ? -1.0 : 1.0;
  return ChainStructure(joint_count(), js, terms);
}

ParamVector RobotDescription::nominal_parameters() const { return nominal_parameters_of(structure()); }

ParamVector RobotDescription::nominal_parameters_of(const ChainStructure& s) const {
  ParamVector p = ParamVector::Zero(s.size());
  for (int i = 0; i < 6; ++i) p[i] = base_in_tracker[static_cast<std::size_t>(i)];
  for (int j = 0; j < s.joints(); ++j) {
    const JointDescription& d = joints[static_cast<std::size_t>(j)];
    if (d.convention == Convention::kPlacement) {
      for (int k = 0; k < 6; ++k) p[s.joint_param(j, k)] = d.placement[static_cast<std::size_t>(k)];
      continue;
    }
    p[s.joint_param(j, 0)] = d.theta_offset_rad;
    p[s.joint_param(j, 1)] = d.d_m;
    p[s.joint_param(j, 2)] = d.a_m;
    p[s.joint_param(j, 3)] = d.alpha_rad;
    if (d.convention == Convention::kHayati) p[s.joint_param(j, 4)] = d.beta_rad;
  }
  p.segment<3>(s.reflector()) = reflector_in_flange_m;
  return p;
}

JointVector RobotDescription::lower_limits() const {
  JointVector v(joint_count());
  for (int j = 0; j < joint_count(); ++j) v[j] = joints[static_cast<std::size_t>(j)].lower_rad;
  return v;
}

JointVector RobotDescription::upper_limits() const {
  JointVector v(joint_count());
  for (int j = 0; j < joint_count(); ++j) v[j] = joints[static_cast<std::size_t>(j)].upper_rad;
  return v;
}

JointVector RobotDescription::reference() const {
  if (reference_posture_rad.size() == joint_count()) return reference_posture_rad;
  JointVector v = JointVector::Zero(joint_count());
  for (int j = 0; j < joint_count(); ++j) {
    if (joints[static_cast<std::size_t>(j)].locked) v[j] = joints[static_cast<std::size_t>(j)].locked_value;
  }
  return v;
}

namespace {
/// A joint as Pre * M(q) * Post with M the motion about / along `axis` (parameters.hpp).
struct Split {
  Eigen::Isometry3d pre = Eigen::Isometry3d::Identity(), post = Eigen::Isometry3d::Identity();
  Vector3d axis = Vector3d::UnitZ();
};
Split split(const JointDescription& j) {
  using Eigen::AngleAxisd;
  using Eigen::Translation3d;
  const Vector3d X = Vector3d::UnitX(), Y = Vector3d::UnitY(), Z = Vector3d::UnitZ();
  const bool pr = j.type == JointType::kPrismatic;
  Split s;
  switch (j.convention) {
    case Convention::kStandardDh:
    case Convention::kHayati:
      // Rz(q + theta) Tz(d) ... = Rz(q) [Rz(theta) Tz(d) ...]; prismatic: Rz(theta) Tz(d) Tz(q) [...].
      s.pre = pr ? Eigen::Isometry3d(AngleAxisd(j.theta_offset_rad, Z) * Translation3d(0, 0, j.d_m)) : Eigen::Isometry3d::Identity();
      s.post = (pr ? Eigen::Isometry3d::Identity() : Eigen::Isometry3d(AngleAxisd(j.theta_offset_rad, Z) * Translation3d(0, 0, j.d_m))) *
               Translation3d(j.a_m, 0, 0) * AngleAxisd(j.alpha_rad, X);
      if (j.convention == Convention::kHayati) s.post = s.post * AngleAxisd(j.beta_rad, Y);
      break;
    case Convention::kModifiedDh:
      s.pre = Eigen::Isometry3d(AngleAxisd(j.alpha_rad, X) * Translation3d(j.a_m, 0, 0) * AngleAxisd(j.theta_offset_rad, Z));
      if (pr) s.pre = s.pre * Translation3d(0, 0, j.d_m);
      if (!pr) s.post = Eigen::Isometry3d(Translation3d(0, 0, j.d_m));
      break;
    case Convention::kPlacement: {
      const auto& p = j.placement;
      s.pre = Translation3d(p[0], p[1], p[2]) * AngleAxisd(p[5], Z) * AngleAxisd(p[4], Y) * AngleAxisd(p[3], X);
      s.axis = j.axis;
      break;
    }
  }
  return s;
}
}  // namespace

std::array<double, 6> xyz_rpy(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  std::array<double, 6> v{T.translation()[0], T.translation()[1], T.translation()[2], 0, 0, 0};
  const double c = std::hypot(R(0, 0), R(1, 0));
  v[4] = std::atan2(-R(2, 0), c);
  if (c > 1e-12) {
    v[3] = std::atan2(R(2, 1), R(2, 2));
    v[5] = std::atan2(R(1, 0), R(0, 0));
  } else {  // pitch +-90 deg: roll and yaw turn about the same axis; put it all in yaw
    v[3] = 0;
    v[5] = std::atan2(-R(0, 1), R(1, 1));
  }
  return v;
}

RobotDescription placement_form(const RobotDescription& robot) {
  RobotDescription out = robot;
  Eigen::Isometry3d carry = Eigen::Isometry3d::Identity();  // the previous joint's Post
  for (std::size_t j = 0; j < robot.joints.size(); ++j) {
    const Split s = split(robot.joints[j]);
    JointDescription& d = out.joints[j];
    d.convention = Convention::kPlacement;
    d.placement = xyz_rpy(carry * s.pre);
    d.axis = s.axis;
    d.theta_offset_rad = d.d_m = d.a_m = d.alpha_rad = d.beta_rad = 0;
    carry = s.post;
  }
  out.reflector_in_flange_m = carry * robot.reflector_in_flange_m;
  return out;
}

double position_conditioning(const KinematicModel& model, const JointVector& q) {
  Vector3d p;
  JointJacobian J(3, model.joints());
  model.position_and_jacobian(q, p, J);
  model.zero_locked(J);
  if (J.cols() < 3) return 0.0;  // fewer than 3 joints never span the space: not a position posture
  const Eigen::JacobiSVD<JointJacobian> svd(J);
  const auto& s = svd.singularValues();
  return s[0] > 0 ? s[2] / s[0] : 0.0;
}

namespace {
std::string joint_label(const RobotDescription& r, int j) {
  const auto& d = r.joints[static_cast<std::size_t>(j)];
  return "joint " + std::to_string(j + 1) + (d.name.empty() ? "" : " (" + d.name + ")");
}
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
}  // namespace

std::string posture_problem(const RobotDescription& robot, const JointVector& q, double min_conditioning) {
  const int n = robot.joint_count();
  if (q.size() != n) return std::to_string(q.size()) + " values for " + std::to_string(n) + " joints";
  for (int j = 0; j < n; ++j) {
    const auto& d = robot.joints[static_cast<std::size_t>(j)];
    const bool prismatic = d.type == JointType::kPrismatic;
    if (!std::isfinite(q[j]) || q[j] < d.lower_rad || q[j] > d.upper_rad) {
      return joint_label(robot, j) + " = " + num(q[j]) + (prismatic ? " m" : " rad") + " is outside its limits [" +
             num(d.lower_rad) + ", " + num(d.upper_rad) + "]";
    }
  }
  if (n < 3) return {};  // a chain of one or two joints reaches a curve or a surface: no rank to lose
  const KinematicModel model = robot.nominal_model();
  const double c = position_conditioning(model, q);
  if (c >= min_conditioning) return {};
  // Which joint, moved alone by a fifth of a radian (or 2 cm) inside its limits, removes it.
  int best = -1;
  double best_c = c, best_to = 0;
  for (int j = 0; j < n; ++j) {
    const auto& d = robot.joints[static_cast<std::size_t>(j)];
    if (d.locked) continue;
    const double step = d.type == JointType::kPrismatic ? 0.02 : 0.2;
    for (double s : {step, -step}) {
      JointVector t = q;
      t[j] = std::clamp(q[j] + s, d.lower_rad, d.upper_rad);
      const double ct = position_conditioning(model, t);
      if (ct > best_c) best_c = ct, best = j, best_to = t[j];
    }
  }
  std::string m = "a singular posture (the reflector's position Jacobian loses rank: sigma3/sigma1 = " + num(c) +
                  "; the inverse kinematics cannot work around it)";
  if (best >= 0 && best_c >= min_conditioning) {
    m += "; moving " + joint_label(robot, best) + " from " + num(q[best]) + " to " + num(best_to) + " removes it";
  } else {
    m += "; no single joint moved by 0.2 rad removes it: bend the elbow and the wrist";
  }
  return m;
}

}  // namespace pa10
