// The digital twin's configuration file (YAML): parse_twin_config / load_twin_config.
#include "pa10/io/robot_io.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/vcan/twin.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace pa10::vcan {

TwinConfig parse_twin_config(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw FileError(path, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw FileError(path, 0, "", std::string("YAML: ") + e.what());
  }
  TwinConfig c;
  std::map<std::string, double*> num = {
      {"dh_length_sigma_m", &c.dh_length_sigma_m}, {"dh_angle_sigma_rad", &c.dh_angle_sigma_rad},
      {"base_length_sigma_m", &c.base_length_sigma_m}, {"base_angle_sigma_rad", &c.base_angle_sigma_rad},
      {"reflector_sigma_m", &c.reflector_sigma_m}, {"geometric_scale", &c.geometric_scale},
      {"gear_amplitude_rad", &c.gear_amplitude_rad}, {"motor_ripple_rad", &c.motor_ripple_rad},
      {"gear_scale", &c.gear_scale}, {"compliance_scale", &c.compliance_scale},
      {"unmodelled_amplitude_rad", &c.unmodelled_amplitude_rad},
      {"unmodelled_scale", &c.unmodelled_scale}, {"repeatability_ppm", &c.repeatability_ppm},
      {"visit_scatter_m", &c.visit_scatter_m},
      {"accuracy_ppm", &c.accuracy_ppm}, {"tracker_scale", &c.tracker_scale},
      {"uncertainty_spread", &c.uncertainty_spread}, {"tool_sigma_m", &c.tool_sigma_m},
      {"probe_sigma_rad", &c.probe_sigma_rad}, {"orientation_noise_rad", &c.orientation_noise_rad}};
  if (!root.IsMap()) throw FileError(path, 1, "", "expected a YAML mapping");
  for (const auto& kv : root) {
    const int line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar()) throw FileError(path, line, "", "keys must be plain names");
    const std::string key = kv.first.Scalar();
    try {
      if (key == "robot") {
        const std::filesystem::path rp = kv.second.as<std::string>();
        c.robot_path = rp.is_absolute() ? rp.string()
                                        : (std::filesystem::path(path).parent_path() / rp).string();
      } else if (key == "tool") {
        const std::filesystem::path tp = kv.second.as<std::string>();
        c.tool = io::load_tool_yaml(tp.is_absolute() ? tp.string() : (std::filesystem::path(path).parent_path() / tp).string());
      } else if (key == "seed") {
        c.seed = kv.second.as<unsigned>();
      } else if (key == "compliance_rad") {
        if (!kv.second.IsSequence()) throw FileError(path, line, key, "expected a list (one value per compliance term of the robot)");
        c.compliance_rad.clear();
        for (const auto& v : kv.second) {
          const double x = v.as<double>();
          if (!std::isfinite(x) || x < 0) throw FileError(path, line, key, "must be finite numbers >= 0");
          c.compliance_rad.push_back(x);
        }
      } else if (key == "wobble") {
        // wobble: [{joint: 2, order: 2, translation_m: 5e-5, rotation_rad: 1e-4}, ...] (joint 1-based)
        if (!kv.second.IsSequence()) throw FileError(path, line, key, "expected a list of {joint, order, translation_m, rotation_rad}");
        for (const auto& w : kv.second) {
          TwinConfig::Wobble x;
          for (const auto& f : w) {
            const std::string k = f.first.Scalar();
            if (k == "joint") {
              x.joint = f.second.as<int>() - 1;
            } else if (k == "order") {
              x.order = f.second.as<int>();
            } else if (k == "translation_m") {
              x.translation_m = f.second.as<double>();
            } else if (k == "rotation_rad") {
              x.rotation_rad = f.second.as<double>();
            } else {
              throw FileError(path, f.first.Mark().line + 1, key + "." + k, "unknown key (joint, order, translation_m, rotation_rad)");
            }
          }
          if (x.joint < 0 || x.order < 1 || x.order > kMaxWobble || !(x.translation_m >= 0) || !(x.rotation_rad >= 0) ||
              !std::isfinite(x.translation_m) || !std::isfinite(x.rotation_rad)) {
            throw FileError(path, w.Mark().line + 1, key, "joint >= 1, order 1.." + std::to_string(kMaxWobble) + ", amplitudes finite and >= 0");
          }
          c.wobble.push_back(x);
        }
      } else if (key == "compliance_j2_rad" || key == "compliance_j2_forearm_rad" || key == "compliance_j4_rad") {
        throw FileError(path, line, key, "replaced by compliance_rad: [c1, c2, c3] (one value per compliance term, docs/digital-twin.md)");
      } else if (key == "unmodelled_terms") {
        c.unmodelled_terms = kv.second.as<int>();
        if (c.unmodelled_terms < 0 || c.unmodelled_terms > 8) throw FileError(path, line, key, "must be 0..8");
      } else if (auto it = num.find(key); it != num.end()) {
        *it->second = kv.second.as<double>();
        if (!std::isfinite(*it->second) || *it->second < 0) throw FileError(path, line, key, "must be a finite number >= 0");
      } else {
        throw FileError(path, line, key, "unknown key");
      }
    } catch (const YAML::Exception&) {
      throw FileError(path, line, key, "bad value '" + (kv.second.IsScalar() ? kv.second.Scalar() : "") + "'");
    }
  }
  if (c.robot_path.empty()) throw FileError(path, 1, "robot", "missing (path of the robot description)");
  return c;
}

TwinConfig for_robot(TwinConfig cfg, const RobotDescription& robot) {
  const auto terms = static_cast<std::size_t>(robot.structure().compliance_terms());
  if (cfg.compliance_rad.size() > terms) cfg.compliance_rad.resize(terms);
  return cfg;
}

TwinConfig load_twin_config(const std::string& path) { return parse_twin_config(io::read_text_file(path, "twin file"), path); }

}  // namespace pa10::vcan
