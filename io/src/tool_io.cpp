// The tool file: parse_tool_yaml / load_tool_yaml.
#include "pa10/io/tool_io.hpp"

#include "pa10/io/csv.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/compensator/errors.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

namespace pa10::io {

namespace {
Vector3d vec3(const YAML::Node& n, const std::string& origin, int line, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3) throw FileError(origin, line, key, "expected a list of 3 numbers");
  Vector3d v;
  for (std::size_t i = 0; i < 3; ++i) {
    try {
      v[static_cast<int>(i)] = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw FileError(origin, line, key, "bad number '" + (n[i].IsScalar() ? n[i].Scalar() : "") + "'");
    }
    if (!std::isfinite(v[static_cast<int>(i)])) throw FileError(origin, line, key, "must be finite");
  }
  return v;
}
}  // namespace

Tool parse_tool_yaml(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw FileError(origin, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw FileError(origin, 0, "", std::string("YAML: ") + e.what());
  }
  if (!root.IsMap()) throw FileError(origin, 1, "", "expected a YAML mapping (keys reflectors, probe)");
  Tool t;
  for (const auto& kv : root) {
    const int line = kv.first.Mark().line + 1;
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (key == "reflectors") {
      if (!kv.second.IsSequence()) throw FileError(origin, line, key, "expected a list of {smr, offset_mm}");
      for (const auto& r : kv.second) {
        const int rl = r.Mark().line + 1;
        if (!r.IsMap() || !r["smr"] || !r["offset_mm"]) throw FileError(origin, rl, key, "each reflector needs smr and offset_mm");
        for (const auto& f : r) {
          const std::string k = f.first.Scalar();
          if (k != "smr" && k != "offset_mm") throw FileError(origin, rl, "reflectors." + k, "unknown key (smr, offset_mm)");
        }
        int id = 0;
        try {
          id = r["smr"].as<int>();
        } catch (const YAML::Exception&) {
          throw FileError(origin, rl, "smr", "expected an integer");
        }
        if (id < 1 || id >= kMaxReflectors) {
          throw FileError(origin, rl, "smr", std::to_string(id) + " is not 1.." + std::to_string(kMaxReflectors - 1) +
                                                 " (0 is the robot file's reflector)");
        }
        if (t.index_of(id) >= 0) throw FileError(origin, rl, "smr", std::to_string(id) + " given twice");
        t.smr.push_back(id);
        t.offset_m.push_back(vec3(r["offset_mm"], origin, rl, "offset_mm") * 1e-3);
        t.offset_std_m.push_back(Vector3d::Zero());
      }
    } else if (key == "probe") {
      const YAML::Node& p = kv.second;
      if (!p.IsMap()) throw FileError(origin, line, key, "expected a mapping (rpy_rad: [roll, pitch, yaw])");
      for (const auto& f : p) {
        if (f.first.Scalar() != "rpy_rad") throw FileError(origin, line, "probe." + f.first.Scalar(), "unknown key (rpy_rad)");
      }
      t.probe = true;
      if (p["rpy_rad"]) {
        const Vector3d rpy = vec3(p["rpy_rad"], origin, line, "probe.rpy_rad");
        t.R_flange_probe = (Eigen::AngleAxisd(rpy[2], Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vector3d::UnitY()) *
                            Eigen::AngleAxisd(rpy[0], Vector3d::UnitX()))
                               .toRotationMatrix();
      }
    } else {
      throw FileError(origin, line, key, "unknown key (reflectors, probe)");
    }
  }
  // Ascending ids, as the calibration keeps them.
  std::vector<std::size_t> order(t.smr.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return t.smr[a] < t.smr[b]; });
  Tool s = t;
  for (std::size_t i = 0; i < order.size(); ++i) {
    s.smr[i] = t.smr[order[i]];
    s.offset_m[i] = t.offset_m[order[i]];
  }
  return s;
}

Tool load_tool_yaml(const std::string& path) { return parse_tool_yaml(read_text_file(path, "tool file"), path); }

}  // namespace pa10::io
