#include "pa10/calib/urdf.hpp"

#include "pa10/calib/markup.hpp"
#include "pa10/compensator/parameters.hpp"

#include <cstdio>
#include <sstream>

namespace pa10::calib {
namespace {
std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string origin(double x, double y, double z, double r, double p, double w) {
  return "<origin xyz=\"" + num(x) + " " + num(y) + " " + num(z) + "\" rpy=\"" + num(r) + " " + num(p) + " " + num(w) + "\"/>";
}
}  // namespace

std::string export_urdf(const Calibration& c, const UrdfOptions& o) {
  const ParamVector& p = c.parameters;
  const bool nongeometric = !p.tail<kNumParams - kNumGeometricParams>().isZero(0.0);
  std::ostringstream u;
  const std::string name = xml_escape(o.robot_name.empty() ? c.robot.name : o.robot_name);
  u << "<?xml version=\"1.0\"?>\n"
    << "<!-- pa10cal export-urdf: the calibrated geometric chain of " << name << " (calibration method '" << xml_escape(c.method)
    << "').\n"
    << "     Root: the tracker frame; tracker_to_base is the calibrated tracker->base pose; joint_i turns about z by q_i plus\n"
    << "     the calibrated theta offset; dh_i is Tz(d_i) Tx(a_i) Rx(alpha_i); reflector is the calibrated reflector offset\n"
    << "     in the flange frame (frame_7). Lengths m, angles rad.\n"
    << "     Not in this file (a URDF cannot hold them):"
    << (nongeometric ? " this calibration's Method I terms (gear transmission sinusoids, joint compliance) are NOT applied here;" : "")
    << (c.network ? " the learned network (Method II) is NOT applied here;" : "")
    << " use the calibration file with the compensator (pa10cal correct, pa10rt) for the full model.\n"
    << "     Joint velocity/effort limits are placeholders: the robot description gives position limits only. -->\n";
  u << "<robot name=\"" << name << "\">\n";
  u << "  <link name=\"tracker\"/>\n  <link name=\"base_link\"/>\n";
  u << "  <joint name=\"tracker_to_base\" type=\"fixed\">\n    <parent link=\"tracker\"/>\n    <child link=\"base_link\"/>\n    "
    << origin(p[param::kBaseX], p[param::kBaseY], p[param::kBaseZ], p[param::kBaseRoll], p[param::kBasePitch], p[param::kBaseYaw])
    << "\n  </joint>\n";
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string i = std::to_string(j + 1);
    const std::string parent = j == 0 ? "base_link" : "frame_" + std::to_string(j);
    const auto& jd = c.robot.joints[static_cast<std::size_t>(j)];
    u << "  <link name=\"joint_" << i << "_link\"/>\n  <link name=\"frame_" << i << "\"/>\n";
    u << "  <joint name=\"joint_" << i << "\" type=\"revolute\">\n    <parent link=\"" << parent << "\"/>\n    <child link=\"joint_" << i
      << "_link\"/>\n    " << origin(0, 0, 0, 0, 0, p[param::dh(j, param::kTheta)]) << "\n    <axis xyz=\"0 0 1\"/>\n"
      << "    <limit lower=\"" << num(jd.lower_rad) << "\" upper=\"" << num(jd.upper_rad) << "\" effort=\"" << num(o.effort_nm)
      << "\" velocity=\"" << num(o.velocity_rad_s) << "\"/>\n  </joint>\n";
    u << "  <joint name=\"dh_" << i << "\" type=\"fixed\">\n    <parent link=\"joint_" << i << "_link\"/>\n    <child link=\"frame_" << i
      << "\"/>\n    " << origin(p[param::dh(j, param::kA)], 0, p[param::dh(j, param::kD)], p[param::dh(j, param::kAlpha)], 0, 0)
      << "\n  </joint>\n";
  }
  u << "  <link name=\"reflector\"/>\n";
  u << "  <joint name=\"reflector_mount\" type=\"fixed\">\n    <parent link=\"frame_7\"/>\n    <child link=\"reflector\"/>\n    "
    << origin(p[param::kReflector], p[param::kReflector + 1], p[param::kReflector + 2], 0, 0, 0) << "\n  </joint>\n";
  u << "</robot>\n";
  return u.str();
}

}  // namespace pa10::calib
