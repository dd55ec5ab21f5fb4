#include "pa10/calib/calibration_file.hpp"

#include "pa10/calib/robot_io.hpp"
#include "pa10/compensator/errors.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace pa10::calib {

// The fit statistics in the file: every field by name, a missing one keeps its default.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FitSummary, iterations, termination, seconds, rms_before_mm, mean_before_mm,
                                                rms_after_mm, mean_after_mm, max_after_mm, candidates, effective_rank,
                                                relative_threshold, unidentifiable, singular_values_scaled)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NetworkSummary, input, epochs, best_epoch, n_train, n_validation, train_rmse_rad,
                                                validation_rmse_rad, seconds, target_solve_worst_residual_m, seed)

namespace {

using json = nlohmann::json;

json matrix_json(const Eigen::MatrixXd& M) {
  json a = json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    a.push_back(row);
  }
  return a;
}
json vector_json(const Eigen::VectorXd& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }

struct Reader {
  std::string origin;
  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    throw FileError(origin, 0, path, msg);
  }
  const json& at(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) fail(path + "." + key, "missing");
    return j.at(key);
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(path, "not finite");
    return v;
  }
  Eigen::VectorXd vec(const json& j, Eigen::Index n, const std::string& path) const {
    if (!j.is_array() || static_cast<Eigen::Index>(j.size()) != n) {
      fail(path, "expected an array of " + std::to_string(n) + " numbers");
    }
    Eigen::VectorXd v(n);
    for (Eigen::Index i = 0; i < n; ++i) v[i] = number(j[i], path + "[" + std::to_string(i) + "]");
    return v;
  }
  Eigen::MatrixXd mat(const json& j, Eigen::Index rows, Eigen::Index cols, const std::string& path) const {
    if (!j.is_array() || static_cast<Eigen::Index>(j.size()) != rows) {
      fail(path, "expected " + std::to_string(rows) + " rows");
    }
    Eigen::MatrixXd M(rows, cols);
    for (Eigen::Index r = 0; r < rows; ++r) M.row(r) = vec(j[r], cols, path + "[" + std::to_string(r) + "]").transpose();
    return M;
  }
};

}  // namespace

json to_json(const Calibration& c) {
  json j;
  j["schema"] = "pa10cal.calibration";
  j["version"] = kCalibrationSchemaVersion;
  j["method"] = c.method;
  j["robot_yaml"] = robot_to_yaml(c.robot);
  json params = json::array();
  const auto& t = parameter_table();
  for (int i = 0; i < kNumParams; ++i) {
    params.push_back({{"name", t[i].name},
                      {"value", c.parameters[i]},
                      {"unit", std::string(unit_name(t[i].unit))},
                      {"identified", c.identified.test(i)},
                      {"nominal_registered", c.nominal_registered[i]}});
  }
  j["parameters"] = params;
  if (c.network) {
    const auto& n = *c.network;
    j["network"] = {{"input", n.input},       {"activation", n.activation},
                    {"inputs", n.inputs()},   {"hidden", n.hidden()},
                    {"outputs", kNumJoints},  {"W1", matrix_json(n.W1)},
                    {"b1", vector_json(n.b1)}, {"W2", matrix_json(n.W2)},
                    {"b2", vector_json(n.b2)}, {"input_mean", vector_json(n.in_mean)},
                    {"input_scale", vector_json(n.in_scale)}, {"output_mean", vector_json(n.out_mean)},
                    {"output_scale", vector_json(n.out_scale)},
                    {"units", "input: m (position, tracker frame) or rad (joints); output: rad"}};
  } else {
    j["network"] = nullptr;
  }
  json fit = json::object();
  if (c.fit.geometric) fit["geometric"] = *c.fit.geometric;
  if (c.fit.method1) fit["method1"] = *c.fit.method1;
  if (c.fit.network) fit["network"] = *c.fit.network;
  if (c.fit.mean_after_mm) fit["mean_after_mm"] = *c.fit.mean_after_mm;
  j["fit"] = fit;
  return j;
}

const Calibration& find_method(const std::vector<Calibration>& cals, const std::string& method) {
  for (const auto& c : cals) {
    if (c.method == method) return c;
  }
  throw Error("no '" + method + "' calibration among the " + std::to_string(cals.size()) + " given");
}

Calibration from_json(const json& j, const std::string& origin) {
  const Reader rd{origin};
  Calibration c;
  if (!j.is_object()) rd.fail("", "expected a JSON object");
  if (rd.at(j, "schema", "") != "pa10cal.calibration") rd.fail("schema", "not a pa10cal calibration file");
  const json& ver = rd.at(j, "version", "");
  if (!ver.is_number_integer() || ver.get<int>() != kCalibrationSchemaVersion) {
    rd.fail("version", "unsupported version " + ver.dump() + " (this build reads " +
                           std::to_string(kCalibrationSchemaVersion) + ")");
  }
  const json& method = rd.at(j, "method", "");
  if (!method.is_string()) rd.fail("method", "expected a string");
  c.method = method.get<std::string>();
  if (c.method != "nominal" && c.method != "geometric" && c.method != "method1" && c.method != "nn") {
    rd.fail("method", "unknown method '" + c.method + "'");
  }
  const json& ry = rd.at(j, "robot_yaml", "");
  if (!ry.is_string()) rd.fail("robot_yaml", "expected a string");
  c.robot = parse_robot_yaml(ry.get<std::string>(), origin + ":robot_yaml");
  const json& ps = rd.at(j, "parameters", "");
  if (!ps.is_array() || ps.size() != kNumParams) rd.fail("parameters", "expected 68 parameters");
  const auto& t = parameter_table();
  for (int i = 0; i < kNumParams; ++i) {
    const std::string path = "parameters[" + std::to_string(i) + "]";
    const json& name = rd.at(ps[i], "name", path);
    if (!name.is_string() || name.get<std::string>() != t[i].name) {
      rd.fail(path + ".name", "expected '" + t[i].name + "' at this position");
    }
    c.parameters[i] = rd.number(rd.at(ps[i], "value", path), path + ".value");
    c.nominal_registered[i] = rd.number(rd.at(ps[i], "nominal_registered", path), path + ".nominal_registered");
    const json& idf = rd.at(ps[i], "identified", path);
    if (!idf.is_boolean()) rd.fail(path + ".identified", "expected true/false");
    c.identified.set(i, idf.get<bool>());
  }
  const json& net = rd.at(j, "network", "");
  if (!net.is_null()) {
    NetworkWeights n;
    const json& inp = rd.at(net, "input", "network");
    if (!inp.is_string() || (inp != "position" && inp != "joints")) rd.fail("network.input", "must be 'position' or 'joints'");
    n.input = inp.get<std::string>();
    if (rd.at(net, "activation", "network") != "tanh") rd.fail("network.activation", "only 'tanh' is supported");
    const Eigen::Index in = n.input == "position" ? 3 : kNumJoints;
    const json& hj = rd.at(net, "hidden", "network");
    if (!hj.is_number_integer() || hj.get<int>() < 1 || hj.get<int>() > 10000) rd.fail("network.hidden", "expected 1..10000");
    const Eigen::Index h = hj.get<int>();
    n.W1 = rd.mat(rd.at(net, "W1", "network"), h, in, "network.W1");
    n.b1 = rd.vec(rd.at(net, "b1", "network"), h, "network.b1");
    n.W2 = rd.mat(rd.at(net, "W2", "network"), kNumJoints, h, "network.W2");
    n.b2 = rd.vec(rd.at(net, "b2", "network"), kNumJoints, "network.b2");
    n.in_mean = rd.vec(rd.at(net, "input_mean", "network"), in, "network.input_mean");
    n.in_scale = rd.vec(rd.at(net, "input_scale", "network"), in, "network.input_scale");
    n.out_mean = rd.vec(rd.at(net, "output_mean", "network"), kNumJoints, "network.output_mean");
    n.out_scale = rd.vec(rd.at(net, "output_scale", "network"), kNumJoints, "network.output_scale");
    if ((n.in_scale.array() <= 0).any()) rd.fail("network.input_scale", "must be > 0");
    if ((n.out_scale.array() <= 0).any()) rd.fail("network.output_scale", "must be > 0");
    c.network = n;
  } else if (c.method == "nn") {
    rd.fail("network", "method 'nn' needs a network");
  }
  // "fit" is informative (statistics of how the file was made): read what is there, typed (a
  // missing key keeps its default); a value of the wrong type is an error naming its path.
  if (j.contains("fit") && j["fit"].is_object()) {
    const json& f = j["fit"];
    auto read = [&](const char* key, auto& out) {
      if (!f.contains(key) || f[key].is_null()) return;
      try {
        out = f[key].get<typename std::decay_t<decltype(out)>::value_type>();
      } catch (const json::exception& e) {
        rd.fail(std::string("fit.") + key, std::string("wrong type (") + e.what() + ")");
      }
    };
    read("geometric", c.fit.geometric);
    read("method1", c.fit.method1);
    read("network", c.fit.network);
    read("mean_after_mm", c.fit.mean_after_mm);
  }
  return c;
}

void save_calibration(const std::string& path, const Calibration& c) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw FileError(path, 0, "", "cannot write calibration file");
    out << std::setprecision(17) << to_json(c).dump(1) << "\n";
    if (!out) throw FileError(path, 0, "", "write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw FileError(path, 0, "", "cannot replace the file");
}

Calibration load_calibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError(path, 0, "", "cannot open calibration file");
  json j;
  try {
    in >> j;
  } catch (const json::parse_error& e) {
    throw FileError(path, 0, "", std::string("JSON syntax error: ") + e.what());
  }
  return from_json(j, path);
}

CompensatorParams make_compensator_params(const Calibration& c, const CompensatorSettings& s) {
  CompensatorParams p;
  p.model = KinematicModel(c.parameters);
  p.nominal = KinematicModel(c.nominal_registered);
  p.limits = {c.robot.lower_limits(), c.robot.upper_limits()};
  p.reference = c.robot.reference_posture_rad;
  p.settings = s;
  if (c.network) {
    const auto& n = *c.network;
    if (n.hidden() != kHidden) {
      throw Error("calibration network has " + std::to_string(n.hidden()) + " hidden units; this build's compensator is compiled for " +
                  std::to_string(kHidden) + " (PA10_MLP_HIDDEN)");
    }
    if (n.input == "position") {
      p.input = NetworkInput::kPosition;
      p.net_position.set(n.W1, n.b1, n.W2, n.b2, n.in_mean, n.in_scale, n.out_mean, n.out_scale);
    } else {
      p.input = NetworkInput::kJoints;
      p.net_joints.set(n.W1, n.b1, n.W2, n.b2, n.in_mean, n.in_scale, n.out_mean, n.out_scale);
    }
  }
  std::string why;
  if (!p.finalize(&why)) throw Error("calibration does not validate for the compensator: " + why);
  return p;
}

std::string export_header(const Calibration& c) {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "// Generated by pa10cal export-header from a '" << c.method << "' calibration. Do not edit.\n"
    << "#pragma once\n#include <array>\n\nnamespace pa10::compiled {\n\n";
  auto arr = [&](const char* name, const double* d, Eigen::Index n) {
    o << "inline constexpr std::array<double, " << n << "> " << name << " = {";
    for (Eigen::Index i = 0; i < n; ++i) o << (i ? ", " : "") << d[i];
    o << "};\n";
  };
  o << "inline constexpr const char* kMethod = \"" << c.method << "\";\n";
  arr("kParameters", c.parameters.data(), kNumParams);
  arr("kNominalRegistered", c.nominal_registered.data(), kNumParams);
  const Vector7d lo = c.robot.lower_limits(), up = c.robot.upper_limits();
  arr("kLowerLimits", lo.data(), kNumJoints);
  arr("kUpperLimits", up.data(), kNumJoints);
  arr("kReferencePosture", c.robot.reference_posture_rad.data(), kNumJoints);
  if (c.network) {
    const auto& n = *c.network;
    o << "inline constexpr int kNetworkInput = " << (n.input == "position" ? 1 : 2) << ";  // 1 position, 2 joints\n";
    o << "inline constexpr int kInputs = " << n.inputs() << ", kHidden = " << n.hidden() << ";\n";
    // Row-major W1 (H x In) and W2 (7 x H).
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> W1 = n.W1, W2 = n.W2;
    arr("kW1", W1.data(), W1.size());
    arr("kB1", n.b1.data(), n.b1.size());
    arr("kW2", W2.data(), W2.size());
    arr("kB2", n.b2.data(), n.b2.size());
    arr("kInputMean", n.in_mean.data(), n.in_mean.size());
    arr("kInputScale", n.in_scale.data(), n.in_scale.size());
    arr("kOutputMean", n.out_mean.data(), n.out_mean.size());
    arr("kOutputScale", n.out_scale.data(), n.out_scale.size());
  } else {
    o << "inline constexpr int kNetworkInput = 0;\ninline constexpr int kInputs = 3, kHidden = 0;\n";
    for (const char* n : {"kW1", "kB1", "kW2", "kB2", "kInputMean", "kInputScale", "kOutputMean", "kOutputScale"}) {
      o << "inline constexpr std::array<double, 0> " << n << " = {};\n";
    }
  }
  o << "\n}  // namespace pa10::compiled\n";
  return o.str();
}

}  // namespace pa10::calib
