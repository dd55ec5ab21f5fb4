#include "pa10/calib/input_checks.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>

namespace pa10::calib {
namespace {

__attribute__((format(printf, 1, 2))) std::string fmt(const char* f, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, f);
  std::vsnprintf(buf, sizeof buf, f, ap);
  va_end(ap);
  return buf;
}

/// The registration's best scale: Umeyama with scale of the nominal positions onto the measured.
void check_scale(const RobotDescription& robot, const std::vector<io::Measurement>& m, const InputCheckOptions& o,
                 std::vector<InputProblem>& out) {
  const KinematicModel nominal = robot.nominal_model();
  std::vector<Vector3d> model, measured;
  for (const auto& x : m) {
    if (x.smr != 0 || x.drift_check || x.q_rad.size() != robot.joint_count()) continue;
    model.push_back(nominal.position(x.q_rad));
    measured.push_back(x.p_tracker_m);
  }
  if (model.size() < 4) return;
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(model.size())), dst(3, src.cols());
  for (std::size_t i = 0; i < model.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = model[i];
    dst.col(static_cast<Eigen::Index>(i)) = measured[i];
  }
  // Poses that span nothing (all at one point) say nothing about the scale.
  const Vector3d mean = src.rowwise().mean();
  if (!((src.colwise() - mean).norm() > 1e-6)) return;
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
  const double s = std::cbrt(T.topLeftCorner<3, 3>().determinant());
  if (s > 1.0 / o.max_scale_ratio && s < o.max_scale_ratio) return;
  std::string hint;
  if (std::abs(std::log10(s) + 3) < 0.3) {
    hint = ": metres under x_mm? The position columns are read in mm (multiply by 1000)";
  } else if (std::abs(std::log10(s) - 3) < 0.3) {
    hint = ": micrometres under x_mm? The position columns are read in mm";
  } else if (std::abs(std::log10(s) + 1) < 0.2) {
    hint = ": centimetres under x_mm? The position columns are read in mm";
  } else {
    hint = ": the position columns are read in mm, the description in m; check the units of both";
  }
  out.push_back({"x_mm,y_mm,z_mm", fmt("the measured positions are %.4g times the model's (the best scale of a registration of the "
                                       "nominal model onto them, over %zu poses)",
                                       s, model.size()) +
                                       hint});
}

void check_limits(const RobotDescription& robot, const std::vector<io::Measurement>& m, const InputCheckOptions& o,
                  std::vector<InputProblem>& out) {
  for (int j = 0; j < robot.joint_count(); ++j) {
    const auto& d = robot.joints[static_cast<std::size_t>(j)];
    const double tol = std::max(o.limit_tolerance_rad, o.limit_tolerance_share * (d.upper_rad - d.lower_rad));
    int outside = 0, first_line = 0;
    double first_value = 0, worst = 0, max_abs = 0;
    bool fits_as_degrees = true;
    for (const auto& x : m) {
      if (x.q_rad.size() <= j) continue;
      const double v = x.q_rad[j];
      max_abs = std::max(max_abs, std::abs(v));
      const double deg = v * std::numbers::pi / 180.0;
      if (deg < d.lower_rad - tol || deg > d.upper_rad + tol) fits_as_degrees = false;
      const double beyond = std::max(d.lower_rad - v, v - d.upper_rad);
      if (beyond > tol) {
        if (outside++ == 0) first_line = x.line, first_value = v;
        worst = std::max(worst, beyond);
      }
    }
    if (outside == 0) continue;
    const std::string column = "q" + std::to_string(j + 1) + "_rad";
    std::string msg = fmt("%d of %zu values outside joint %d's limits [%.4g, %.4g] by more than %.3g (up to %.4g; first on line %d, value %.6g)",
                          outside, m.size(), j + 1, d.lower_rad, d.upper_rad, tol, worst, first_line, first_value);
    if (d.type == JointType::kRevolute && fits_as_degrees && max_abs > 2 * std::numbers::pi) {
      msg += ": degrees under " + column + "? Joint columns are read in rad (multiply by pi/180)";
    } else {
      msg += ": a different joint order or zero than the description's, or a wrong description";
    }
    out.push_back({column, msg});
  }
}

void check_reflector(const RobotDescription& robot, const InputCheckOptions& o, std::vector<InputProblem>& out) {
  const auto axis = last_axis_of(robot);
  if (!axis || axis->reflector_distance_m >= o.min_reflector_offset_m) return;
  out.push_back({"reflector_in_flange",
                 fmt("the reflector sits on joint %d's axis (%.3g mm from it): that joint's angle moves nothing the tracker "
                     "sees, so its zero and axis cannot be calibrated. Give the reflector's offset on the flange (YAML "
                     "reflector_in_flange; a URDF: --reflector-in-tip x,y,z in m, in the tip link's frame), measured or from "
                     "its drawing; a calibration estimates it from there",
                     axis->joint + 1, axis->reflector_distance_m * 1e3)});
}

}  // namespace

std::optional<LastAxis> last_axis_of(const RobotDescription& robot) {
  // The last driven joint: its angle must move the reflector.
  int last = -1;
  for (int j = robot.joint_count() - 1; j >= 0; --j) {
    if (!robot.joints[static_cast<std::size_t>(j)].locked) {
      last = j;
      break;
    }
  }
  if (last < 0 || robot.joints[static_cast<std::size_t>(last)].type != JointType::kRevolute) return std::nullopt;
  const KinematicModel nominal = robot.nominal_model();
  const JointVector q = robot.reference();
  std::array<Vector3d, kMaxJoints> origin, axis;
  nominal.joint_axes(q, origin, axis);
  const Vector3d r = nominal.position(q) - origin[static_cast<std::size_t>(last)];
  const Vector3d a = axis[static_cast<std::size_t>(last)].normalized();
  Matrix3d R;
  Vector3d t;
  nominal.flange_pose(q, R, t);
  LastAxis out;
  out.joint = last;
  out.reflector_distance_m = (r - r.dot(a) * a).norm();
  out.axis_in_flange = R.transpose() * a;  // a rotation of the arm turns both alike: the same at any q
  return out;
}

Vector3d reflector_off_axis(const RobotDescription& robot, const LastAxis& axis, double offset_m) {
  const Vector3d a = axis.axis_in_flange.normalized();
  // The flange axis most perpendicular to the joint's, made exactly perpendicular.
  Eigen::Index k = 0;
  a.cwiseAbs().minCoeff(&k);
  Vector3d u = Vector3d::Unit(k) - a[k] * a;
  u.normalize();
  return robot.reflector_in_flange_m + offset_m * u;
}

std::vector<InputProblem> check_inputs(const RobotDescription& robot, const std::vector<io::Measurement>& m, const InputCheckOptions& o) {
  std::vector<InputProblem> out;
  check_limits(robot, m, o, out);
  if (out.empty()) check_scale(robot, m, o, out);  // joints in the wrong unit make any scale meaningless
  check_reflector(robot, o, out);
  return out;
}

}  // namespace pa10::calib
