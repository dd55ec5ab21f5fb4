#include "pa10/io/robot_io.hpp"

#include "pa10/compensator/errors.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

namespace pa10::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Ctx {
  std::string origin;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& field, const std::string& msg) const {
    const int line = n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
    throw FileError(origin, line, field, msg);
  }
};

void check_keys(const Ctx& c, const YAML::Node& map, const std::string& where,
                const std::set<std::string>& allowed) {
  if (!map.IsMap()) c.fail(map, where, "expected a mapping");
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) c.fail(kv.first, where, "keys must be plain names");
    const std::string key = kv.first.Scalar();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      c.fail(kv.first, where.empty() ? key : where + "." + key,
             "unknown key (allowed: " + list + ")");
    }
  }
}

double number(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) c.fail(n, field, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    c.fail(n, field, "not a number: '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) c.fail(n, field, "must be finite, got '" + n.Scalar() + "'");
  return v;
}

/// An angle given either as `key` (rad) or `key_deg` (degrees); exactly one must be present
/// unless `optional`.
double angle(const Ctx& c, const YAML::Node& map, const std::string& key, const std::string& where,
             bool optional, double def = 0.0) {
  const YAML::Node r = map[key], d = map[key + "_deg"];
  if (r && d) c.fail(d, where + "." + key, "given both as '" + key + "' and '" + key + "_deg'");
  if (r) return number(c, r, where + "." + key);
  if (d) return number(c, d, where + "." + key + "_deg") * kDeg;
  if (!optional) c.fail(map, where + "." + key, "missing (give '" + key + "' in rad or '" + key + "_deg')");
  return def;
}

double length(const Ctx& c, const YAML::Node& map, const std::string& key, const std::string& where) {
  const YAML::Node n = map[key];
  if (!n) c.fail(map, where + "." + key, "missing (length in m)");
  return number(c, n, where + "." + key);
}

constexpr const char* kConventions = "standard_dh, modified_dh, hayati or placement";

Convention convention(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) c.fail(n, field, "expected a name (" + std::string(kConventions) + ")");
  const std::string v = n.Scalar();
  for (Convention k : {Convention::kStandardDh, Convention::kModifiedDh, Convention::kHayati, Convention::kPlacement}) {
    if (v == to_string(k)) return k;
  }
  c.fail(n, field, "unsupported '" + v + "' (" + kConventions + ")");
}

std::array<double, 3> triple(const Ctx& c, const YAML::Node& map, const std::string& key, const std::string& where,
                             double scale, bool optional) {
  const YAML::Node n = map[key];
  std::array<double, 3> v{};
  if (!n) {
    if (!optional) c.fail(map, where + "." + key, "missing (a list of 3 numbers)");
    return v;
  }
  if (!n.IsSequence() || n.size() != 3) c.fail(n, where + "." + key, "expected a list of 3 numbers");
  for (std::size_t i = 0; i < 3; ++i) v[i] = number(c, n[i], where + "." + key + "[" + std::to_string(i + 1) + "]") * scale;
  return v;
}

}  // namespace

RobotDescription parse_robot_yaml_checked(const std::string& text, const std::string& origin, bool check_singularity);

RobotDescription parse_robot_yaml(const std::string& text, const std::string& origin, bool check_singularity) {
  // Every YAML conversion the checks below do not anticipate (a list where a name belongs, …)
  // is still an error that names the file and the line, not a yaml-cpp exception.
  try {
    return parse_robot_yaml_checked(text, origin, check_singularity);
  } catch (const YAML::Exception& e) {
    throw FileError(origin, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "bad value: " + e.msg);
  }
}

/// A joint's type, convention and geometry (DH, Hayati or placement keys) from its node.
static void parse_joint_geometry(const Ctx& c, const YAML::Node& jn, const std::string& where, Convention robot_convention, JointDescription& jd) {
  if (jn["name"]) jd.name = jn["name"].as<std::string>();
  if (const YAML::Node t = jn["type"]) {
    const std::string ts = t.as<std::string>();
    if (ts == "revolute") {
      jd.type = JointType::kRevolute;
    } else if (ts == "prismatic") {
      jd.type = JointType::kPrismatic;
    } else {
      c.fail(t, where + ".type", "unknown joint type '" + ts + "' (revolute, prismatic)");
    }
  }
  jd.convention = jn["convention"] ? convention(c, jn["convention"], where + ".convention") : robot_convention;
  if (jd.convention == Convention::kPlacement) {
    for (const char* k : {"theta", "theta_deg", "d", "a", "alpha", "alpha_deg", "beta", "beta_deg"}) {
      if (jn[k]) c.fail(jn[k], where + "." + k, "not a key of the placement convention (xyz, rpy, axis)");
    }
    const auto xyz = triple(c, jn, "xyz", where, 1.0, false);
    const bool deg = jn["rpy_deg"].IsDefined();
    if (deg && jn["rpy"]) c.fail(jn["rpy_deg"], where + ".rpy", "given both as 'rpy' and 'rpy_deg'");
    const auto rpy = triple(c, jn, deg ? "rpy_deg" : "rpy", where, deg ? kDeg : 1.0, false);
    for (int k = 0; k < 3; ++k) {
      jd.placement[static_cast<std::size_t>(k)] = xyz[static_cast<std::size_t>(k)];
      jd.placement[static_cast<std::size_t>(k + 3)] = rpy[static_cast<std::size_t>(k)];
    }
    if (jn["axis"]) {
      const auto ax = triple(c, jn, "axis", where, 1.0, false);
      const Vector3d a(ax[0], ax[1], ax[2]);
      if (!(a.norm() > 1e-9)) c.fail(jn["axis"], where + ".axis", "must not be zero");
      jd.axis = a.normalized();
    }
  } else {
    if (jn["xyz"] || jn["rpy"] || jn["rpy_deg"] || jn["axis"]) {
      c.fail(jn, where, "xyz / rpy / axis belong to the placement convention, not " + std::string(to_string(jd.convention)));
    }
    jd.theta_offset_rad = angle(c, jn, "theta", where, true);
    jd.d_m = length(c, jn, "d", where);
    jd.a_m = length(c, jn, "a", where);
    jd.alpha_rad = angle(c, jn, "alpha", where, false);
    if (jd.convention == Convention::kHayati) {
      jd.beta_rad = angle(c, jn, "beta", where, true);
    } else if (jn["beta"] || jn["beta_deg"]) {
      c.fail(jn["beta"] ? jn["beta"] : jn["beta_deg"], where + ".beta", "only the hayati convention has beta");
    }
  }
}

/// Joint `j` (0-based) of the description: every key checked, errors naming joints[j+1].KEY.
static JointDescription parse_joint(const Ctx& c, const YAML::Node& jn, int j, Convention robot_convention) {
  const std::string where = "joints[" + std::to_string(j + 1) + "]";
  check_keys(c, jn, where,
             {"name", "type", "convention", "theta", "theta_deg", "d", "a", "alpha", "alpha_deg", "beta", "beta_deg",
              "xyz", "rpy", "rpy_deg", "axis", "lower", "lower_deg", "upper", "upper_deg", "gear_ratio", "locked",
              "value", "value_deg", "periods", "wobble", "gravity_offset", "gravity_offset_deg", "mass", "com"});
  JointDescription jd;
  parse_joint_geometry(c, jn, where, robot_convention, jd);
  const bool prismatic = jd.type == JointType::kPrismatic;
  if (prismatic) {
    for (const char* k : {"lower_deg", "upper_deg", "value_deg"}) {
      if (jn[k]) c.fail(jn[k], where + "." + k, "a prismatic joint's limits and value are lengths (m)");
    }
    jd.lower_rad = length(c, jn, "lower", where);
    jd.upper_rad = length(c, jn, "upper", where);
  } else {
    jd.lower_rad = angle(c, jn, "lower", where, false);
    jd.upper_rad = angle(c, jn, "upper", where, false);
  }
  if (!(jd.lower_rad < jd.upper_rad)) {
    c.fail(jn, where + ".lower", "limits reversed or empty: lower must be < upper");
  }
  const YAML::Node g = jn["gear_ratio"];
  if (!g) c.fail(jn, where + ".gear_ratio", "missing (reduction ratio motor:joint)");
  jd.gear_ratio = number(c, g, where + ".gear_ratio");
  if (!(jd.gear_ratio > 0)) c.fail(g, where + ".gear_ratio", "must be > 0");
  if (const YAML::Node l = jn["locked"]) {
    if (!l.IsScalar() || (l.Scalar() != "true" && l.Scalar() != "false")) c.fail(l, where + ".locked", "expected true or false");
    jd.locked = l.Scalar() == "true";
  }
  if (jn["value"] || jn["value_deg"]) {
    if (!jd.locked) c.fail(jn["value"] ? jn["value"] : jn["value_deg"], where + ".value", "only a locked joint has a value");
    jd.locked_value = prismatic ? number(c, jn["value"], where + ".value") : angle(c, jn, "value", where, true);
  }
  if (jd.locked && (jd.locked_value < jd.lower_rad || jd.locked_value > jd.upper_rad)) {
    c.fail(jn, where + ".value", "outside the joint limits");
  }
  if (const YAML::Node ps = jn["periods"]) {
    if (!ps.IsSequence() || ps.size() > static_cast<std::size_t>(kMaxPeriods)) {
      c.fail(ps, where + ".periods", "expected a list of at most " + std::to_string(kMaxPeriods) + " periods per turn");
    }
    jd.periods.clear();
    for (std::size_t k = 0; k < ps.size(); ++k) {
      // `gear`: the joint's gear ratio (the motor turns once per 1/ratio of a joint turn).
      const bool gear = ps[k].IsScalar() && ps[k].Scalar() == "gear";
      const double v = gear ? jd.gear_ratio : number(c, ps[k], where + ".periods[" + std::to_string(k + 1) + "]");
      if (!(v > 0)) c.fail(ps[k], where + ".periods[" + std::to_string(k + 1) + "]", "must be > 0 (cycles per joint turn)");
      jd.periods.push_back(v);
    }
  }
  if (const YAML::Node w = jn["wobble"]) {
    const double v = number(c, w, where + ".wobble");
    if (!(v >= 0 && v <= kMaxWobble) || v != std::floor(v)) {
      c.fail(w, where + ".wobble", "the axis wobble's order: an integer 0 to " + std::to_string(kMaxWobble) + " (harmonics of the joint's angle)");
    }
    jd.wobble = static_cast<int>(v);
    if (jd.wobble > 0 && (jd.locked || prismatic)) {
      c.fail(w, where + ".wobble", std::string("a wobble is a Fourier series of a driven revolute joint's angle; this joint is ") +
                                       (jd.locked ? "locked" : "prismatic"));
    }
  }
  jd.gravity_offset_rad = angle(c, jn, "gravity_offset", where, true);
  if (const YAML::Node ms = jn["mass"]) {
    jd.mass_kg = number(c, ms, where + ".mass");
    if (!(jd.mass_kg >= 0)) c.fail(ms, where + ".mass", "must be >= 0 (kg)");
  }
  if (jn["com"]) {
    if (!jn["mass"]) c.fail(jn["com"], where + ".com", "a centre of mass without its link's mass");
    const auto com = triple(c, jn, "com", where, 1.0, false);
    jd.com_m = Vector3d(com[0], com[1], com[2]);
  }
  return jd;
}

/// The compliant joints (`compliance`: 1-based joint numbers, increasing).
static void parse_compliance(const Ctx& c, const YAML::Node& root, RobotDescription& r) {
  const int nj = r.joint_count();
  if (const YAML::Node cm = root["compliance"]) {
    if (!cm.IsSequence()) c.fail(cm, "compliance", "expected a list of joint numbers (1-based, increasing)");
    for (std::size_t k = 0; k < cm.size(); ++k) {
      const std::string f = "compliance[" + std::to_string(k + 1) + "]";
      const double v = number(c, cm[k], f);
      if (v != std::floor(v) || v < 1 || v > nj) c.fail(cm[k], f, "not a joint number 1.." + std::to_string(nj));
      const int j = static_cast<int>(v) - 1;
      if (!r.compliance.empty() && j <= r.compliance.back()) c.fail(cm[k], f, "joint numbers must increase");
      if (r.joints[static_cast<std::size_t>(j)].locked) c.fail(cm[k], f, "joint " + std::to_string(j + 1) + " is locked");
      if (r.joints[static_cast<std::size_t>(j)].type != JointType::kRevolute) c.fail(cm[k], f, "joint " + std::to_string(j + 1) + " is not revolute");
      r.compliance.push_back(j);
    }
  }
}

/// Where the base stands in the tracker frame and the reflector sits on the flange.
static void parse_placement(const Ctx& c, const YAML::Node& root, RobotDescription& r) {
  const YAML::Node b = root["base_in_tracker"];
  if (b) {
    check_keys(c, b, "base_in_tracker",
               {"x", "y", "z", "roll", "roll_deg", "pitch", "pitch_deg", "yaw", "yaw_deg"});
    r.base_in_tracker[0] = length(c, b, "x", "base_in_tracker");
    r.base_in_tracker[1] = length(c, b, "y", "base_in_tracker");
    r.base_in_tracker[2] = length(c, b, "z", "base_in_tracker");
    r.base_in_tracker[3] = angle(c, b, "roll", "base_in_tracker", false);
    r.base_in_tracker[4] = angle(c, b, "pitch", "base_in_tracker", false);
    r.base_in_tracker[5] = angle(c, b, "yaw", "base_in_tracker", false);
  } else {
    c.fail(root, "base_in_tracker", "missing (nominal pose of the base in the tracker frame)");
  }
  const YAML::Node rf = root["reflector_in_flange"];
  if (!rf) c.fail(root, "reflector_in_flange", "missing (reflector offset in the flange frame, m)");
  check_keys(c, rf, "reflector_in_flange", {"x", "y", "z"});
  for (int i = 0; i < 3; ++i) {
    r.reflector_in_flange_m[i] = length(c, rf, std::string(1, "xyz"[i]), "reflector_in_flange");
  }
}

/// The reference posture (rad or deg; within the limits), else the limits' middle.
static void parse_reference_posture(const Ctx& c, const YAML::Node& root, RobotDescription& r, bool check_singularity) {
  const YAML::Node pr = root["reference_posture"], pd = root["reference_posture_deg"];
  if (pr && pd) c.fail(pd, "reference_posture", "given both in rad and in deg");
  if (pr || pd) {
    const YAML::Node n = pr ? pr : pd;
    const std::string f = pr ? "reference_posture" : "reference_posture_deg";
    if (!n.IsSequence() || n.size() != r.joints.size()) {
      c.fail(n, f, "expected a list of " + std::to_string(r.joints.size()) + " joint values (one per joint)");
    }
    r.reference_posture_rad = JointVector::Zero(r.joint_count());
    for (int j = 0; j < r.joint_count(); ++j) {
      if (pd && r.joints[static_cast<std::size_t>(j)].type == JointType::kPrismatic) {
        c.fail(n[j], f + "[" + std::to_string(j + 1) + "]", "joint " + std::to_string(j + 1) + " is prismatic: give the posture in rad / m");
      }
      r.reference_posture_rad[j] =
          number(c, n[j], f + "[" + std::to_string(j + 1) + "]") * (pd ? kDeg : 1.0);
      if (r.reference_posture_rad[j] < r.joints[static_cast<std::size_t>(j)].lower_rad ||
          r.reference_posture_rad[j] > r.joints[static_cast<std::size_t>(j)].upper_rad) {
        c.fail(n[j], f + "[" + std::to_string(j + 1) + "]", "outside the joint limits");
      }
    }
    if (check_singularity) {
      if (const std::string why = posture_problem(r, r.reference_posture_rad); !why.empty()) c.fail(n, f, why);
    }
  } else {
    r.reference_posture_rad = r.reference();
  }
}

/// The working box (`workspace`: lo, hi in m, base frame).
static void parse_workspace(const Ctx& c, const YAML::Node& root, RobotDescription& r) {
  if (const YAML::Node w = root["workspace"]) {
    check_keys(c, w, "workspace", {"lo", "hi"});
    RobotDescription::Box box;
    for (const char* k : {"lo", "hi"}) {
      const YAML::Node v = w[k];
      const std::string f = std::string("workspace.") + k;
      if (!v || !v.IsSequence() || v.size() != 3) c.fail(v ? v : w, f, "expected [x, y, z] in m (base frame)");
      for (int i = 0; i < 3; ++i) (k[0] == 'l' ? box.lo_m : box.hi_m)[i] = number(c, v[i], f + "[" + std::to_string(i + 1) + "]");
    }
    if (!((box.hi_m - box.lo_m).array() > 0).all()) c.fail(w, "workspace", "hi must exceed lo on every axis");
    r.workspace = box;
  }
}

/// The tolerances of the nominal geometry (the prior) and of what the model leaves out.
static void parse_tolerances(const Ctx& c, const YAML::Node& root, RobotDescription& r) {
  if (const YAML::Node t = root["tolerances"]) {
    check_keys(c, t, "tolerances", {"dh_length", "dh_angle", "dh_angle_deg", "base_length", "base_angle", "base_angle_deg", "reflector",
                                    "unmodelled", "unmodelled_length", "unmodelled_nugget"});
    auto& g = r.tolerances;
    const auto positive = [&](const std::string& key, bool is_angle) {
      const YAML::Node n = t[key].IsDefined() ? t[key] : t[key + "_deg"];
      const double v = is_angle ? angle(c, t, key, "tolerances", false) : length(c, t, key, "tolerances");
      if (!(v > 0)) c.fail(n, "tolerances." + key, "must be > 0 (a 1-sigma tolerance)");
      return v;
    };
    g.dh_length_m = positive("dh_length", false);
    g.dh_angle_rad = positive("dh_angle", true);
    g.base_length_m = positive("base_length", false);
    g.base_angle_rad = positive("base_angle", true);
    g.reflector_m = positive("reflector", false);
    g.unmodelled_m = positive("unmodelled", false);
    if (t["unmodelled_length"]) {
      g.unmodelled_length_m = positive("unmodelled_length", false);
      g.unmodelled_nugget = t["unmodelled_nugget"] ? number(c, t["unmodelled_nugget"], "tolerances.unmodelled_nugget") : 0.0;
      if (!(g.unmodelled_nugget >= 0 && g.unmodelled_nugget <= 1)) {
        c.fail(t["unmodelled_nugget"], "tolerances.unmodelled_nugget", "must be in [0, 1] (the share of the unmodelled variance that is independent per pose)");
      }
    } else if (t["unmodelled_nugget"]) {
      c.fail(t["unmodelled_nugget"], "tolerances.unmodelled_nugget", "needs tolerances.unmodelled_length (the correlation length)");
    }
  }
}

RobotDescription parse_robot_yaml_checked(const std::string& text, const std::string& origin, bool check_singularity) {
  const Ctx c{origin};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw FileError(origin, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
  if (!root || !root.IsMap()) throw FileError(origin, 1, "", "expected a YAML mapping at the top level");
  check_keys(c, root, "",
             {"name", "convention", "notes", "joints", "compliance", "base_in_tracker", "reflector_in_flange",
              "reference_posture", "reference_posture_deg", "tolerances", "workspace", "gravity", "driver"});
  RobotDescription r;
  if (!root["name"]) c.fail(root, "name", "missing");
  r.name = root["name"].as<std::string>();
  if (const YAML::Node d = root["driver"]) {
    const std::string v = d.IsScalar() ? d.as<std::string>() : std::string();
    if (v != "pa10-can" && v != "none") c.fail(d, "driver", "unknown driver '" + v + "' (pa10-can, none)");
    if (v != "none") r.driver = v;
  }
  const YAML::Node conv = root["convention"];
  if (!conv) c.fail(root, "convention", "missing (" + std::string(kConventions) + ")");
  const Convention robot_convention = convention(c, conv, "convention");
  const YAML::Node joints = root["joints"];
  if (!joints) c.fail(root, "joints", "missing");
  if (!joints.IsSequence()) c.fail(joints, "joints", "expected a list of joints, base to flange");
  if (joints.size() < 1 || joints.size() > static_cast<std::size_t>(kMaxJoints)) {
    c.fail(joints, "joints", "expected 1 to " + std::to_string(kMaxJoints) + " joints, got " + std::to_string(joints.size()));
  }
  const int nj = static_cast<int>(joints.size());
  r.joints.resize(static_cast<std::size_t>(nj));
  for (int j = 0; j < nj; ++j) r.joints[static_cast<std::size_t>(j)] = parse_joint(c, joints[j], j, robot_convention);
  parse_compliance(c, root, r);
  try {
    (void)r.structure();
  } catch (const std::invalid_argument& e) {
    c.fail(joints, "joints", e.what());
  }
  parse_placement(c, root, r);
  parse_reference_posture(c, root, r, check_singularity);
  if (const YAML::Node gn = root["gravity"]) {
    if (!gn.IsSequence() || gn.size() != 3) c.fail(gn, "gravity", "expected [gx, gy, gz] in m/s^2 (base frame)");
    for (int i = 0; i < 3; ++i) r.gravity_base[i] = number(c, gn[i], "gravity[" + std::to_string(i + 1) + "]");
    if (!(r.gravity_base.norm() > 0)) c.fail(root["gravity"], "gravity", "must not be zero (m/s^2, base frame)");
  }
  parse_workspace(c, root, r);
  parse_tolerances(c, root, r);
  return r;
}

RobotDescription load_robot_yaml(const std::string& path) { return parse_robot_yaml(read_text_file(path, "robot description"), path); }

std::string robot_to_yaml(const RobotDescription& r) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap << YAML::Key << "name" << YAML::Value << r.name;
  if (!r.driver.empty()) e << YAML::Key << "driver" << YAML::Value << r.driver;
  e << YAML::Key << "convention" << YAML::Value << "standard_dh";
  e << YAML::Key << "joints" << YAML::Value << YAML::BeginSeq;
  for (const auto& j : r.joints) {
    e << YAML::Flow << YAML::BeginMap;
    if (!j.name.empty()) e << YAML::Key << "name" << YAML::Value << j.name;
    if (j.type == JointType::kPrismatic) e << YAML::Key << "type" << YAML::Value << "prismatic";
    if (j.convention != Convention::kStandardDh) e << YAML::Key << "convention" << YAML::Value << std::string(to_string(j.convention));
    if (j.convention == Convention::kPlacement) {
      e << YAML::Key << "xyz" << YAML::Value << YAML::Flow << YAML::BeginSeq << j.placement[0] << j.placement[1] << j.placement[2]
        << YAML::EndSeq << YAML::Key << "rpy" << YAML::Value << YAML::Flow << YAML::BeginSeq << j.placement[3] << j.placement[4]
        << j.placement[5] << YAML::EndSeq << YAML::Key << "axis" << YAML::Value << YAML::Flow << YAML::BeginSeq << j.axis[0]
        << j.axis[1] << j.axis[2] << YAML::EndSeq;
    } else {
      e << YAML::Key << "theta" << YAML::Value << j.theta_offset_rad << YAML::Key << "d" << YAML::Value << j.d_m << YAML::Key << "a"
        << YAML::Value << j.a_m << YAML::Key << "alpha" << YAML::Value << j.alpha_rad;
      if (j.convention == Convention::kHayati) e << YAML::Key << "beta" << YAML::Value << j.beta_rad;
    }
    e << YAML::Key << "lower" << YAML::Value << j.lower_rad << YAML::Key << "upper" << YAML::Value << j.upper_rad << YAML::Key
      << "gear_ratio" << YAML::Value << j.gear_ratio;
    if (j.locked) e << YAML::Key << "locked" << YAML::Value << true << YAML::Key << "value" << YAML::Value << j.locked_value;
    if (j.periods != std::vector<double>{1.0, 2.0}) {
      e << YAML::Key << "periods" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (double v : j.periods) e << v;
      e << YAML::EndSeq;
    }
 if (j.wobble > 0) e << YAML::Key << "wobble" << YAML::Value << j.wobble;
    if (j.gravity_offset_rad != 0) e << YAML::Key << "gravity_offset" << YAML::Value << j.gravity_offset_rad;
    if (j.mass_kg > 0) {
      e << YAML::Key << "mass" << YAML::Value << j.mass_kg << YAML::Key << "com" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << j.com_m.x() << j.com_m.y() << j.com_m.z() << YAML::EndSeq;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  if (!r.compliance.empty()) {
    e << YAML::Key << "compliance" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int j : r.compliance) e << j + 1;
    e << YAML::EndSeq;
  }
  const char* bn[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  e << YAML::Key << "base_in_tracker" << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (int i = 0; i < 6; ++i) e << YAML::Key << bn[i] << YAML::Value << r.base_in_tracker[i];
  e << YAML::EndMap;
  e << YAML::Key << "reflector_in_flange" << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (int i = 0; i < 3; ++i) e << YAML::Key << bn[i] << YAML::Value << r.reflector_in_flange_m[i];
  e << YAML::EndMap;
  // The posture where one was given; the default (zeros, locked joints at their value) is what
  // reading a file without the key gives, and writing it would make it a posture to check.
  const JointVector ref = r.reference();
  RobotDescription no_posture = r;
  no_posture.reference_posture_rad.resize(0);
  if (ref != no_posture.reference()) {
    e << YAML::Key << "reference_posture" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < ref.size(); ++j) e << ref[j];
    e << YAML::EndSeq;
  }
  if (r.gravity_base != Vector3d(0, 0, -9.81)) {
    e << YAML::Key << "gravity" << YAML::Value << YAML::Flow << YAML::BeginSeq << r.gravity_base.x() << r.gravity_base.y()
      << r.gravity_base.z() << YAML::EndSeq;
  }
  if (r.workspace) {
    e << YAML::Key << "workspace" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (const char* k : {"lo", "hi"}) {
      const Vector3d& v = k[0] == 'l' ? r.workspace->lo_m : r.workspace->hi_m;
      e << YAML::Key << k << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
    }
    e << YAML::EndMap;
  }
  if (r.tolerances.present()) {
    const auto& t = r.tolerances;
    e << YAML::Key << "tolerances" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "dh_length" << YAML::Value
      << t.dh_length_m << YAML::Key << "dh_angle" << YAML::Value << t.dh_angle_rad << YAML::Key << "base_length" << YAML::Value
      << t.base_length_m << YAML::Key << "base_angle" << YAML::Value << t.base_angle_rad << YAML::Key << "reflector" << YAML::Value
      << t.reflector_m << YAML::Key << "unmodelled" << YAML::Value << t.unmodelled_m;
    if (t.unmodelled_length_m > 0) {
      e << YAML::Key << "unmodelled_length" << YAML::Value << t.unmodelled_length_m << YAML::Key << "unmodelled_nugget" << YAML::Value
        << t.unmodelled_nugget;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  return e.c_str();
}

}  // namespace pa10::io

namespace pa10::io {
std::string shipped_data_dir() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("PA10CAL_DATA_DIR"); env && *env) {
    if (!fs::is_directory(fs::path(env) / "robots")) throw Error(std::string("PA10CAL_DATA_DIR=") + env + ": no robots/ in it");
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path dir = exe.parent_path().parent_path() / "share" / "pa10cal";
  if (!ec && fs::is_directory(dir / "robots")) return dir.lexically_normal().string();
  // Programs one level deeper in the build tree (build/tests/cli, …).
  const fs::path up = exe.parent_path().parent_path().parent_path() / "share" / "pa10cal";
  if (!ec && fs::is_directory(up / "robots")) return up.lexically_normal().string();
  throw Error("no shipped robot descriptions found (looked in " + dir.string() + "); give --robot/--twin or set PA10CAL_DATA_DIR");
}
std::string display_path(const std::string& path) {
  try {
    const std::string share = shipped_data_dir() + "/";
    if (path.compare(0, share.size(), share) == 0) return path.substr(share.size()) + " (shipped)";
  } catch (const Error&) {
  }
  return path;
}
}  // namespace pa10::io
