#include "pa10/calib/urdf.hpp"

#include "pa10/calib/markup.hpp"
#include "pa10/compensator/parameters.hpp"

#include "pa10/compensator/errors.hpp"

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

namespace {
/// One URDF origin being packed from elementary ops: translations first (they commute within
/// one frame), then Rz, Ry, Rx in that order (URDF's rpy is R = Rz(yaw) Ry(pitch) Rx(roll)).
struct Origin {
  double xyz[3] = {0, 0, 0}, rpy[3] = {0, 0, 0};
  int stage = 0;  // 0 translating, 1 after yaw, 2 after pitch, 3 after roll
  bool empty = true;
  std::string text() const { return origin(xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]); }
};
}  // namespace

std::string export_urdf(const Calibration& c, const UrdfOptions& o) {
  const KinematicModel model = c.model();
  const ChainStructure& cs = model.structure();
  const bool nongeometric = model.has_nongeometric();
  const int n = cs.joints();
  std::ostringstream u;
  const std::string name = xml_escape(o.robot_name.empty() ? c.robot.name : o.robot_name);
  u << "<?xml version=\"1.0\"?>\n"
    << "<!-- pa10cal export-urdf: the calibrated geometric chain of " << name << " (" << n << " joints; calibration method '"
    << xml_escape(c.method) << "').\n"
    << "     Root: the tracker frame; tracker_to_base is the calibrated tracker->base pose; joint_i moves by q_i (about or along\n"
    << "     its axis, its origin holding the calibrated offset); the fixed dh_i after it hold the rest of link i's calibrated\n"
    << "     parameters, each an exact translation and rotation (no Euler conversion); flange is the last link frame and\n"
    << "     reflector the calibrated reflector offset in it. Lengths m, angles rad.\n"
    << "     Not in this file (a URDF cannot hold them):"
    << (nongeometric ? " this calibration's Method I terms (gear transmission sinusoids, joint compliance, axis wobble) are NOT applied here;" : "")
    << (c.network ? " the learned network (Method II) is NOT applied here;" : "")
    << " use the calibration file with the compensator (pa10cal correct, pa10rt) for the full model.\n"
    << "     Joint velocity/effort limits are placeholders: the robot description gives position limits only. -->\n";
  u << "<robot name=\"" << name << "\">\n";
  u << "  <link name=\"tracker\"/>\n";
  std::string parent = "tracker";
  int joint = -1;  // the last moving joint written (-1: none yet, the base)
  int fixed_count = 0;
  Origin pending;
  auto flush = [&](const std::string& child) {
    std::string jname;
    const std::string k = fixed_count ? "_" + std::to_string(fixed_count + 1) : "";
    jname = joint < 0 ? "tracker_to_base" + k : "dh_" + std::to_string(joint + 1) + k;
    ++fixed_count;
    u << "  <link name=\"" << child << "\"/>\n";
    u << "  <joint name=\"" << jname << "\" type=\"fixed\">\n    <parent link=\"" << parent << "\"/>\n    <child link=\"" << child
      << "\"/>\n    " << pending.text() << "\n  </joint>\n";
    parent = child;
    pending = Origin{};
  };
  auto next_child = [&]() {
    const std::string k = fixed_count ? "_" + std::to_string(fixed_count + 1) : "";
    return joint < 0 ? "base_link" + k : "frame_" + std::to_string(joint + 1) + k;
  };
  using Op = KinematicModel::Op;
  for (int i = 0; i < model.op_count(); ++i) {
    const Op& op = model.op(i);
    if (op.wobble) continue;  // not a URDF quantity: like the other non-geometric terms, not exported
    if (op.motion) {
      const int j = op.joint;
      const JointStructure& js = cs.joint(j);
      const bool rot = op.kind == Op::kRz || op.kind == Op::kRu;
      if (op.kind == Op::kRz && pending.stage >= 1) flush(next_child());
      if (op.kind == Op::kTz && pending.stage >= 1) flush(next_child());
      if (op.kind == Op::kRz) pending.rpy[2] = op.value;
      if (op.kind == Op::kTz) pending.xyz[2] += op.value;
      const Vector3d axis = (op.kind == Op::kRz || op.kind == Op::kTz) ? Vector3d::UnitZ() : js.axis;
      const auto& jd = c.robot.joints[static_cast<std::size_t>(j)];
      const std::string jn = std::to_string(j + 1);
      u << "  <link name=\"joint_" << jn << "_link\"/>\n";
      u << "  <joint name=\"joint_" << jn << "\" type=\"" << (js.locked ? "fixed" : rot ? "revolute" : "prismatic") << "\">\n    <parent link=\""
        << parent << "\"/>\n    <child link=\"joint_" << jn << "_link\"/>\n    ";
      if (js.locked && (op.kind == Op::kRu || op.kind == Op::kTu)) {
        throw Error("export-urdf: joint " + jn + " is a locked placement joint with a free axis; not supported");
      }
      if (js.locked) {
        // A locked axis is part of the fixed chain at its value.
        Origin at = pending;
        if (op.kind == Op::kRz) at.rpy[2] += js.locked_value;
        if (op.kind == Op::kTz) at.xyz[2] += js.locked_value;
        u << at.text() << "\n  </joint>\n";
      } else {
        u << pending.text() << "\n    <axis xyz=\"" << num(axis[0]) << " " << num(axis[1]) << " " << num(axis[2]) << "\"/>\n"
          << "    <limit lower=\"" << num(jd.lower_rad) << "\" upper=\"" << num(jd.upper_rad) << "\" effort=\"" << num(o.effort_nm)
          << "\" velocity=\"" << num(o.velocity_rad_s) << "\"/>\n  </joint>\n";
      }
      parent = "joint_" + jn + "_link";
      pending = Origin{};
      joint = j;
      fixed_count = 0;
      continue;
    }
    switch (op.kind) {
      case Op::kTx:
      case Op::kTy:
      case Op::kTz:
        if (pending.stage > 0) flush(next_child());
        pending.xyz[op.kind - Op::kTx] += op.value;
        break;
      case Op::kRz:
        if (pending.stage >= 1) flush(next_child());
        pending.rpy[2] = op.value;
        pending.stage = 1;
        break;
      case Op::kRy:
        if (pending.stage >= 2) flush(next_child());
        pending.rpy[1] = op.value;
        pending.stage = 2;
        break;
      case Op::kRx:
        if (pending.stage >= 3) flush(next_child());
        pending.rpy[0] = op.value;
        pending.stage = 3;
        break;
      default: break;
    }
  }
  // The rest of the last link: the flange frame.
  {
    const std::string jname = "dh_" + std::to_string(joint + 1) + (fixed_count ? "_" + std::to_string(fixed_count + 1) : "");
    u << "  <link name=\"flange\"/>\n";
    u << "  <joint name=\"" << jname << "\" type=\"fixed\">\n    <parent link=\"" << parent << "\"/>\n    <child link=\"flange\"/>\n    "
      << pending.text() << "\n  </joint>\n";
  }
  const Vector3d r = c.parameters.segment<3>(cs.reflector());
  u << "  <link name=\"reflector\"/>\n";
  u << "  <joint name=\"reflector_mount\" type=\"fixed\">\n    <parent link=\"flange\"/>\n    <child link=\"reflector\"/>\n    "
    << origin(r[0], r[1], r[2], 0, 0, 0) << "\n  </joint>\n";
  u << "</robot>\n";
  return u.str();
}

}  // namespace pa10::calib
