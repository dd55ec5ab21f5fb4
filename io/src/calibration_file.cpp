#include <nlohmann/json.hpp>
#include "pa10/io/calibration_file.hpp"

#include <Eigen/Geometry>

#include "pa10/io/robot_io.hpp"
#include "pa10/compensator/errors.hpp"

#include <cmath>
#include <cctype>
#include <fstream>
#include <memory>
#include <iomanip>
#include <sstream>

namespace pa10::io {

// The fit statistics in the file: every field by name, a missing one keeps its default.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FitSummary, iterations, termination, seconds, rms_before_mm, mean_before_mm,
                                                rms_after_mm, mean_after_mm, max_after_mm, candidates, effective_rank,
                                                relative_threshold, unidentifiable, singular_values_scaled, loss, noise_source,
                                                noise_mm, noise_mrad, tracker_share, robust_scale, downweighted, gross)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NetworkSummary, input, loss, teacher, teacher_samples, teacher_sigma_rad, epochs, best_epoch, n_train, n_validation,
                                                train_rmse_rad, validation_rmse_rad, train_rmse_tip_mm,
                                                validation_rmse_tip_mm, weight_decay, dropped_inputs, refit_on_all, excluded, seconds,
                                                target_solve_worst_residual_m, seed)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ResidualSummary, base, support, excluded, iterations, inputs, signal_std_mm,
                                                noise_std_mm, log_marginal_likelihood, seconds, train_mean_mm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CvRow, method, mean_mm, median_mm, p95_mm, max_mm, se_mm, paired_diff_mm,
                                                paired_se_mm, seconds, error)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CrossValidation, folds, poses, seed, fold_kind, wall_seconds, threads, peak_memory_mib, rows, shipped, reason)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(UnmodelledFieldSummary, rms_per_axis_mm, length_mm, nugget, pairs)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(StationSummary, registration, measurements, poses, rms_mm, chi2_dof, sigma_mean_mm,
                                                sigma_max_mm, rotation_sigma_mrad, reflector_shift_mm)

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

json residual_json(const ResidualModel& r) {
  json in = {{"joints_used", std::vector<bool>(r.inputs.joint_used.begin(), r.inputs.joint_used.begin() + r.inputs.joints)},
             {"position_used", r.inputs.position_used},
             {"position_center_m", vector_json(r.inputs.position_center_m)}};
  if (!r.inputs.position_axes.isIdentity(0.0)) in["position_axes"] = matrix_json(r.inputs.position_axes);
  json j = {{"inputs", in},
            {"inverse_length_scales", vector_json(r.inverse_length)},
            {"coverage_radius", r.coverage_radius},
            {"support_q_rad", matrix_json(r.support_q)}};
  if (r.data_q.rows()) j["data_q_rad"] = matrix_json(r.data_q);
  if (r.has_mean()) {
    j["signal_std_m"] = r.signal_std_m;
    j["noise_std_m"] = r.noise_std_m;
    j["alpha_m"] = matrix_json(r.alpha);
    j["excluded"] = r.excluded;
    j["iterations"] = r.iterations;
    j["log_marginal_likelihood"] = r.log_marginal_likelihood;
  }
  if (r.temporal()) {
    j["time_column"] = r.time_column;
    j["time_inverse_length"] = r.time_inverse_length;
    j["support_t"] = vector_json(r.support_t);
  }
  return j;
}

ResidualModel read_residual(const Reader& rd, const json& j, const std::string& path, bool with_mean, int joints, int max_support = kResidualMaxSupport) {
  ResidualModel r;
  const json& in = rd.at(j, "inputs", path);
  const json& ju = rd.at(in, "joints_used", path + ".inputs");
  if (!ju.is_array() || static_cast<int>(ju.size()) != joints) {
    rd.fail(path + ".inputs.joints_used", "expected " + std::to_string(joints) + " true/false (one per joint)");
  }
  r.inputs.joints = joints;
  for (int k = 0; k < joints; ++k) {
    if (!ju[k].is_boolean()) rd.fail(path + ".inputs.joints_used[" + std::to_string(k) + "]", "expected true/false");
    r.inputs.joint_used[k] = ju[k].get<bool>();
  }
  const json& pu = rd.at(in, "position_used", path + ".inputs");
  if (!pu.is_boolean()) rd.fail(path + ".inputs.position_used", "expected true/false");
  r.inputs.position_used = pu.get<bool>();
  r.inputs.position_center_m = rd.vec(rd.at(in, "position_center_m", path + ".inputs"), 3, path + ".inputs.position_center_m");
  if (in.contains("position_axes")) {
    const Eigen::Matrix3d A = rd.mat(in["position_axes"], 3, 3, path + ".inputs.position_axes");
    if (!(A * A.transpose()).isIdentity(1e-9) || A.determinant() < 0) rd.fail(path + ".inputs.position_axes", "expected a rotation matrix");
    r.inputs.position_axes = A;
  }
  const Eigen::Index d = r.inputs.count();
  r.inverse_length = rd.vec(rd.at(j, "inverse_length_scales", path), d, path + ".inverse_length_scales");
  if ((r.inverse_length.array() <= 0).any()) rd.fail(path + ".inverse_length_scales", "must be > 0");
  r.coverage_radius = rd.number(rd.at(j, "coverage_radius", path), path + ".coverage_radius");
  if (r.coverage_radius < 0) rd.fail(path + ".coverage_radius", "must be >= 0");
  const json& sq = rd.at(j, "support_q_rad", path);
  if (!sq.is_array() || sq.size() > static_cast<std::size_t>(max_support)) {
    rd.fail(path + ".support_q_rad", "expected up to " + std::to_string(max_support) + " rows" +
                                         (max_support == kResidualMaxSupport ? " (PA10_RESIDUAL_MAX_SUPPORT)" : ""));
  }
  const Eigen::Index n = static_cast<Eigen::Index>(sq.size());
  r.support_q = rd.mat(sq, n, joints, path + ".support_q_rad");
  if (j.contains("data_q_rad")) {
    const json& dq = j["data_q_rad"];
    if (!dq.is_array()) rd.fail(path + ".data_q_rad", "expected rows of joint values");
    r.data_q = rd.mat(dq, static_cast<Eigen::Index>(dq.size()), joints, path + ".data_q_rad");
  }
  if (with_mean) {
    r.signal_std_m = rd.number(rd.at(j, "signal_std_m", path), path + ".signal_std_m");
    r.noise_std_m = rd.number(rd.at(j, "noise_std_m", path), path + ".noise_std_m");
    if (!(r.signal_std_m > 0) || !(r.noise_std_m > 0)) rd.fail(path + ".signal_std_m", "standard deviations must be > 0");
    r.alpha = rd.mat(rd.at(j, "alpha_m", path), n, 3, path + ".alpha_m");
    if (j.contains("excluded") && j["excluded"].is_number_integer()) r.excluded = j["excluded"].get<int>();
    if (j.contains("iterations") && j["iterations"].is_number_integer()) r.iterations = j["iterations"].get<int>();
  }
  return r;
}

}  // namespace

int Tool::index_of(int id) const {
  for (std::size_t i = 0; i < smr.size(); ++i) {
    if (smr[i] == id) return static_cast<int>(i);
  }
  return -1;
}

std::vector<std::string> Tool::parameter_names() const {
  std::vector<std::string> n;
  for (int id : smr) {
    for (const char* a : {"x", "y", "z"}) n.push_back("smr" + std::to_string(id) + "_" + a);
  }
  if (probe) n.insert(n.end(), {"probe_rx", "probe_ry", "probe_rz"});
  return n;
}

namespace {
json tool_json(const Tool& t) {
  json r = json::array();
  for (std::size_t k = 0; k < t.smr.size(); ++k) {
    const Vector3d sd = k < t.offset_std_m.size() ? t.offset_std_m[k] : Vector3d::Zero();  // a tool file's: none
    r.push_back({{"smr", t.smr[k]},
                 {"offset_in_flange_m", {t.offset_m[k][0], t.offset_m[k][1], t.offset_m[k][2]}},
                 {"std_m", {sd[0], sd[1], sd[2]}}});
  }
  json j = {{"reflectors", r}};
  if (t.probe) {
    const Eigen::Quaterniond q(t.R_flange_probe);
    j["probe"] = {{"orientation_in_flange_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                  {"std_rad", {t.probe_std_rad[0], t.probe_std_rad[1], t.probe_std_rad[2]}}};
  }
  return j;
}
json drift_json(const Drift& d) {
  json sessions = json::array();
  for (std::size_t k = 0; k < d.values.size(); ++k) {
    const DriftVector& v = d.values[k];
    const DriftVector sd = k < d.stds.size() ? d.stds[k] : DriftVector::Zero();
    sessions.push_back({{"translation_m", {v[0], v[1], v[2]}},
                        {"rotation_rad", {v[3], v[4], v[5]}},
                        {"scale", v[6]},
                        {"translation_std_m", {sd[0], sd[1], sd[2]}},
                        {"rotation_std_rad", {sd[3], sd[4], sd[5]}},
                        {"scale_std", sd[6]}});
  }
  return {{"kind", to_string(d.kind)},
          {"time_column", d.time_column},
          {"reference_time", d.reference_time},
          {"centre_m", {d.centre_m[0], d.centre_m[1], d.centre_m[2]}},
          {"scale", d.scale},
          {"times", d.times},
          {"values", sessions},
          {"source", d.source},
          {"model", "p_t = p + d + w x (p - centre) + s (p - centre); sessions: values[k] from times[k-1]; "
                    "spline: linear between the knots times[k]; the last value is the reference (0)"}};
}

Drift read_drift(const Reader& rd, const json& j) {
  Drift d;
  const json& kind = rd.at(j, "kind", "drift");
  if (kind == "sessions") d.kind = Drift::Kind::kSessions;
  else if (kind == "spline") d.kind = Drift::Kind::kSpline;
  else if (kind == "none") d.kind = Drift::Kind::kNone;
  else rd.fail("drift.kind", "expected none, sessions or spline");
  const json& col = rd.at(j, "time_column", "drift");
  if (col != "pose_id" && col != "t_s") rd.fail("drift.time_column", "expected pose_id or t_s");
  d.time_column = col.get<std::string>();
  d.reference_time = rd.number(rd.at(j, "reference_time", "drift"), "drift.reference_time");
  d.centre_m = rd.vec(rd.at(j, "centre_m", "drift"), 3, "drift.centre_m");
  const json& sc = rd.at(j, "scale", "drift");
  if (!sc.is_boolean()) rd.fail("drift.scale", "expected true/false");
  d.scale = sc.get<bool>();
  const json& times = rd.at(j, "times", "drift");
  if (!times.is_array()) rd.fail("drift.times", "expected an array of numbers");
  for (std::size_t k = 0; k < times.size(); ++k) {
    d.times.push_back(rd.number(times[k], "drift.times[" + std::to_string(k) + "]"));
    if (k > 0 && !(d.times[k] > d.times[k - 1])) rd.fail("drift.times[" + std::to_string(k) + "]", "the times must increase");
  }
  const json& vals = rd.at(j, "values", "drift");
  if (!vals.is_array()) rd.fail("drift.values", "expected an array");
  const std::size_t want = d.kind == Drift::Kind::kSessions ? d.times.size() + 1 : d.kind == Drift::Kind::kSpline ? d.times.size() : 0;
  if (d.kind == Drift::Kind::kSpline && d.times.size() < 2) rd.fail("drift.times", "a spline needs two knots at least");
  if (vals.size() != want) rd.fail("drift.values", "expected " + std::to_string(want) + " values for " + std::to_string(d.times.size()) + " times");
  for (std::size_t k = 0; k < vals.size(); ++k) {
    const std::string path = "drift.values[" + std::to_string(k) + "]";
    DriftVector v, sd = DriftVector::Zero();
    v.head<3>() = rd.vec(rd.at(vals[k], "translation_m", path), 3, path + ".translation_m");
    v.segment<3>(3) = rd.vec(rd.at(vals[k], "rotation_rad", path), 3, path + ".rotation_rad");
    v[6] = rd.number(rd.at(vals[k], "scale", path), path + ".scale");
    if (vals[k].contains("translation_std_m")) sd.head<3>() = rd.vec(vals[k]["translation_std_m"], 3, path + ".translation_std_m");
    if (vals[k].contains("rotation_std_rad")) sd.segment<3>(3) = rd.vec(vals[k]["rotation_std_rad"], 3, path + ".rotation_std_rad");
    if (vals[k].contains("scale_std")) sd[6] = rd.number(vals[k]["scale_std"], path + ".scale_std");
    if (v.segment<3>(3).norm() > 0.05 || std::abs(v[6]) > 0.01) rd.fail(path, "a drift of more than 50 mrad or 1 % is not a drift (the model is first order)");
    d.values.push_back(v);
    d.stds.push_back(sd);
  }
  if (j.contains("source") && j["source"].is_string()) d.source = j["source"].get<std::string>();
  return d;
}

}  // namespace

json to_json(const Calibration& c) {
  json j;
  j["schema"] = "pa10cal.calibration";
  j["version"] = kCalibrationSchemaVersion;
  j["method"] = c.method;
  j["robot_yaml"] = robot_to_yaml(c.robot);
  json params = json::array();
  const ChainStructure cs = c.robot.structure();
  const auto t = cs.parameter_table();
  for (int i = 0; i < cs.size(); ++i) {
    params.push_back(json{{"name", t[i].name},
                      {"value", c.parameters[i]},
                      {"unit", std::string(unit_name(t[i].unit))},
                      {"identified", c.identified.test(i)},
                      {"std", c.parameter_std[i]},
                      {"nominal_registered", c.nominal_registered[i]}});
  }
  j["parameters"] = params;
  if (c.network) {
    const auto& n = *c.network;
    j["network"] = {{"input", n.input},       {"activation", n.activation},
                    {"inputs", n.inputs()},   {"hidden", n.hidden()},
                    {"outputs", n.b2.size()},  {"W1", matrix_json(n.W1)},
                    {"b1", vector_json(n.b1)}, {"W2", matrix_json(n.W2)},
                    {"b2", vector_json(n.b2)}, {"input_mean", vector_json(n.in_mean)},
                    {"input_scale", vector_json(n.in_scale)}, {"output_mean", vector_json(n.out_mean)},
                    {"output_scale", vector_json(n.out_scale)},
                    {"units", "input: m (position, tracker frame) or rad (joints); output: rad"}};
  } else {
    j["network"] = nullptr;
  }
  if (c.parameter_covariance.rows() == cs.size()) {
    std::vector<int> idx;
    for (int i = 0; i < cs.size(); ++i) {
      if (c.identified.test(i)) idx.push_back(i);
    }
    json names = json::array();
    Eigen::MatrixXd C(idx.size(), idx.size());
    for (std::size_t a = 0; a < idx.size(); ++a) {
      names.push_back(t[idx[a]].name);
      for (std::size_t b = 0; b < idx.size(); ++b) C(a, b) = c.parameter_covariance(idx[a], idx[b]);
    }
    j["parameter_covariance"] = {{"names", names}, {"matrix", matrix_json(C)}, {"units", "SI (m, rad) products"}};
  }
  j["residual_model"] = c.residual ? residual_json(*c.residual) : json(nullptr);
  j["data_region"] = c.data_region ? residual_json(*c.data_region) : json(nullptr);
  if (c.temporal_residual) j["temporal_residual_model"] = residual_json(*c.temporal_residual);
  json fit = json::object();
  if (c.fit.geometric) fit["geometric"] = *c.fit.geometric;
  if (c.fit.method1) fit["method1"] = *c.fit.method1;
  if (c.fit.network) fit["network"] = *c.fit.network;
  if (c.fit.mean_after_mm) fit["mean_after_mm"] = *c.fit.mean_after_mm;
  if (c.fit.residual) fit["residual"] = *c.fit.residual;
  if (c.fit.cross_validation) fit["cross_validation"] = *c.fit.cross_validation;
  if (c.fit.cross_validation_random) fit["cross_validation_random"] = *c.fit.cross_validation_random;
  if (c.fit.unmodelled_field) fit["unmodelled_field"] = *c.fit.unmodelled_field;
  if (!c.tool.empty()) j["tool"] = tool_json(c.tool);
  if (c.nominal_tool) j["tool_nominal"] = tool_json(*c.nominal_tool);
  if (c.drift.active()) j["drift"] = drift_json(c.drift);
  if (c.fit.drift_selection) fit["drift_selection"] = *c.fit.drift_selection;
  if (c.fit.wobble_selection) fit["wobble_selection"] = *c.fit.wobble_selection;
  if (c.fit.station) fit["station"] = *c.fit.station;
  j["fit"] = fit;
  return j;
}


const Calibration& find_method(const std::vector<Calibration>& cals, const std::string& method) {
  for (const auto& c : cals) {
    if (c.method == method) return c;
  }
  throw Error("no '" + method + "' calibration among the " + std::to_string(cals.size()) + " given");
}

/// The Method II network (`network`; null: none) of a chain of nj joints.
static std::optional<NetworkWeights> read_network(const Reader& rd, const json& net, int nj) {
  if (net.is_null()) return std::nullopt;
  NetworkWeights n;
  const json& inp = rd.at(net, "input", "network");
  if (!inp.is_string() || (inp != "position" && inp != "joints")) rd.fail("network.input", "must be 'position' or 'joints'");
  n.input = inp.get<std::string>();
  if (rd.at(net, "activation", "network") != "tanh") rd.fail("network.activation", "only 'tanh' is supported");
  const Eigen::Index in = n.input == "position" ? 3 : nj;
  const json& hj = rd.at(net, "hidden", "network");
  if (!hj.is_number_integer() || hj.get<int>() < 1 || hj.get<int>() > 10000) rd.fail("network.hidden", "expected 1..10000");
  const Eigen::Index h = hj.get<int>();
  n.W1 = rd.mat(rd.at(net, "W1", "network"), h, in, "network.W1");
  n.b1 = rd.vec(rd.at(net, "b1", "network"), h, "network.b1");
  n.W2 = rd.mat(rd.at(net, "W2", "network"), nj, h, "network.W2");
  n.b2 = rd.vec(rd.at(net, "b2", "network"), nj, "network.b2");
  n.in_mean = rd.vec(rd.at(net, "input_mean", "network"), in, "network.input_mean");
  n.in_scale = rd.vec(rd.at(net, "input_scale", "network"), in, "network.input_scale");
  n.out_mean = rd.vec(rd.at(net, "output_mean", "network"), nj, "network.output_mean");
  n.out_scale = rd.vec(rd.at(net, "output_scale", "network"), nj, "network.output_scale");
  if ((n.in_scale.array() <= 0).any()) rd.fail("network.input_scale", "must be > 0");
  if ((n.out_scale.array() <= 0).any()) rd.fail("network.output_scale", "must be > 0");
  return n;
}

/// A tool on the flange (`key`: "tool", "tool_nominal"): its reflectors and 6-DoF probe.
static Tool read_tool(const Reader& rd, const json& tj, const std::string& key) {
  Tool t;
  const json& refl = rd.at(tj, "reflectors", key);
  if (!refl.is_array()) rd.fail(key + ".reflectors", "expected an array");
  for (std::size_t k = 0; k < refl.size(); ++k) {
    const std::string path = key + ".reflectors[" + std::to_string(k) + "]";
    const json& id = rd.at(refl[k], "smr", path);
    if (!id.is_number_integer() || id.get<int>() < 1 || id.get<int>() >= kMaxReflectors || t.index_of(id.get<int>()) >= 0) {
      rd.fail(path + ".smr", "expected a reflector id from 1 to " + std::to_string(kMaxReflectors - 1) + ", each once");
    }
    t.smr.push_back(id.get<int>());
    t.offset_m.push_back(rd.vec(rd.at(refl[k], "offset_in_flange_m", path), 3, path + ".offset_in_flange_m"));
    t.offset_std_m.push_back(refl[k].contains("std_m") ? Vector3d(rd.vec(refl[k]["std_m"], 3, path + ".std_m")) : Vector3d::Zero());
  }
  if (tj.contains("probe") && !tj["probe"].is_null()) {
    const Eigen::VectorXd q = rd.vec(rd.at(tj["probe"], "orientation_in_flange_wxyz", key + ".probe"), 4, key + ".probe.orientation_in_flange_wxyz");
    if (std::abs(q.norm() - 1) > 1e-6) rd.fail(key + ".probe.orientation_in_flange_wxyz", "not a unit quaternion");
    t.probe = true;
    t.R_flange_probe = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    if (tj["probe"].contains("std_rad")) t.probe_std_rad = rd.vec(tj["probe"]["std_rad"], 3, key + ".probe.std_rad");
  }
  return t;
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
  // The method that made the file (calib's registry names them); what the compensator does with
  // it is read from the file's sections, never from the name. A name is a plain identifier.
  if (c.method.empty() || c.method.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos ||
      !std::isalpha(static_cast<unsigned char>(c.method[0]))) {
    rd.fail("method", "'" + c.method + "' is not a method name (lower-case letters, digits, '_')");
  }
  const json& ry = rd.at(j, "robot_yaml", "");
  if (!ry.is_string()) rd.fail("robot_yaml", "expected a string");
  c.robot = parse_robot_yaml(ry.get<std::string>(), origin + ":robot_yaml", /*check_singularity=*/false);
  ChainStructure cs;
  try {
    cs = c.robot.structure();
  } catch (const std::invalid_argument& e) {
    rd.fail("robot_yaml", e.what());
  }
  const int nj = cs.joints();
  const json& ps = rd.at(j, "parameters", "");
  if (!ps.is_array() || static_cast<int>(ps.size()) != cs.size()) {
    rd.fail("parameters", "expected " + std::to_string(cs.size()) + " parameters (the robot's chain)");
  }
  const auto t = cs.parameter_table();
  c.parameters = ParamVector::Zero(cs.size());
  c.nominal_registered = ParamVector::Zero(cs.size());
  c.parameter_std = ParamVector::Zero(cs.size());
  for (int i = 0; i < cs.size(); ++i) {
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
    if (ps[i].contains("std")) {  // optional (files before the uncertainty)
      c.parameter_std[i] = rd.number(ps[i]["std"], path + ".std");
      if (c.parameter_std[i] < 0) rd.fail(path + ".std", "must be >= 0");
    }
  }
  c.network = read_network(rd, rd.at(j, "network", ""), nj);
  if (j.contains("parameter_covariance") && !j["parameter_covariance"].is_null()) {
    const json& pc = j["parameter_covariance"];
    const json& names = rd.at(pc, "names", "parameter_covariance");
    if (!names.is_array()) rd.fail("parameter_covariance.names", "expected an array of parameter names");
    std::vector<int> idx;
    for (std::size_t a = 0; a < names.size(); ++a) {
      const int i = names[a].is_string() ? cs.parameter_index(names[a].get<std::string>()) : -1;
      if (i < 0) rd.fail("parameter_covariance.names[" + std::to_string(a) + "]", "not a parameter name");
      idx.push_back(i);
    }
    const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
    const Eigen::MatrixXd C = rd.mat(rd.at(pc, "matrix", "parameter_covariance"), n, n, "parameter_covariance.matrix");
    c.parameter_covariance.setZero(cs.size(), cs.size());
    for (Eigen::Index a = 0; a < n; ++a) {
      for (Eigen::Index b = 0; b < n; ++b) c.parameter_covariance(idx[a], idx[b]) = C(a, b);
    }
  }
  if (j.contains("residual_model") && !j["residual_model"].is_null()) {
    c.residual = read_residual(rd, j["residual_model"], "residual_model", true, nj);
  }
  if (j.contains("temporal_residual_model") && !j["temporal_residual_model"].is_null()) {
    const json& tj = j["temporal_residual_model"];
    ResidualModel r = read_residual(rd, tj, "temporal_residual_model", true, nj, 1500);
    const json& col = rd.at(tj, "time_column", "temporal_residual_model");
    if (col != "pose_id" && col != "t_s") rd.fail("temporal_residual_model.time_column", "expected pose_id or t_s");
    r.time_column = col.get<std::string>();
    r.time_inverse_length = rd.number(rd.at(tj, "time_inverse_length", "temporal_residual_model"), "temporal_residual_model.time_inverse_length");
    if (!(r.time_inverse_length > 0)) rd.fail("temporal_residual_model.time_inverse_length", "must be > 0");
    r.support_t = rd.vec(rd.at(tj, "support_t", "temporal_residual_model"), r.support_q.rows(), "temporal_residual_model.support_t");
    c.temporal_residual = std::move(r);
  }
  if (j.contains("data_region") && !j["data_region"].is_null()) {
    c.data_region = read_residual(rd, j["data_region"], "data_region", false, nj);
  }
  if (j.contains("tool") && !j["tool"].is_null()) c.tool = read_tool(rd, j["tool"], "tool");
  if (j.contains("tool_nominal") && !j["tool_nominal"].is_null()) c.nominal_tool = read_tool(rd, j["tool_nominal"], "tool_nominal");
  if (j.contains("drift") && !j["drift"].is_null()) c.drift = read_drift(rd, j["drift"]);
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
    read("residual", c.fit.residual);
    read("cross_validation", c.fit.cross_validation);
    read("cross_validation_random", c.fit.cross_validation_random);
    read("unmodelled_field", c.fit.unmodelled_field);
    read("drift_selection", c.fit.drift_selection);
    read("wobble_selection", c.fit.wobble_selection);
    read("station", c.fit.station);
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

CompensatorParams make_compensator_params(const Calibration& c, const CompensatorOptions& s) {
  CompensatorParams p;
  const ChainStructure cs = c.robot.structure();
  p.model = KinematicModel(cs, c.parameters);
  p.nominal = KinematicModel(cs, c.nominal_registered);
  p.limits = {c.robot.lower_limits(), c.robot.upper_limits()};
  p.reference = c.robot.reference();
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
  if (c.residual) {
    p.residual = make_residual_field(*c.residual, p.model);
  } else if (c.data_region) {
    p.residual = make_residual_field(*c.data_region, p.model);
  }
  std::string why;
  if (!p.finalize(&why)) throw Error("calibration does not validate for the compensator: " + why);
  return p;
}

std::string export_header(const Calibration& c) {
  if (c.residual) {
    throw Error("export-header does not carry a residual model (its support poses and weights); "
                "load the calibration file with make_compensator_params instead");
  }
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
  // The chain structure (parameters.hpp), one entry per joint.
  const ChainStructure cs = c.robot.structure();
  const int nj = cs.joints();
  o << "inline constexpr int kJoints = " << nj << ";  // " << c.robot.name << "\n";
  std::vector<double> type, conv, locked, locked_value, axis, periods, wobble, period, gravity, gravity_sign, mass, com, torque_scale;
  for (int j = 0; j < nj; ++j) {
    const JointStructure& js = cs.joint(j);
    type.push_back(static_cast<double>(js.type));
    conv.push_back(static_cast<double>(js.convention));
    locked.push_back(js.locked ? 1 : 0);
    locked_value.push_back(js.locked_value);
    for (int k = 0; k < 3; ++k) axis.push_back(js.axis[k]);
    periods.push_back(js.periods);
    wobble.push_back(js.wobble);
    for (int k = 0; k < kMaxPeriods; ++k) period.push_back(js.period[static_cast<std::size_t>(k)]);
    gravity.push_back(js.gravity_offset_rad);
    gravity_sign.push_back(js.gravity_sign);
    mass.push_back(js.mass_kg);
    for (int k = 0; k < 3; ++k) com.push_back(js.com_m[k]);
    torque_scale.push_back(js.torque_scale_nm);
  }
  std::vector<double> cj, cset, ctorque;
  for (int t = 0; t < cs.compliance_terms(); ++t) {
    cj.push_back(cs.compliance_term(t).joint);
    cset.push_back(cs.compliance_term(t).set);
    ctorque.push_back(cs.compliance_term(t).torque ? 1 : 0);
  }
  arr("kJointType", type.data(), nj);
  arr("kJointConvention", conv.data(), nj);
  arr("kJointLocked", locked.data(), nj);
  arr("kJointLockedValue", locked_value.data(), nj);
  arr("kJointAxis", axis.data(), 3 * nj);
  arr("kJointPeriods", periods.data(), nj);
  arr("kJointWobble", wobble.data(), nj);
  arr("kJointPeriod", period.data(), kMaxPeriods * nj);
  arr("kJointGravityOffset", gravity.data(), nj);
  arr("kJointGravitySign", gravity_sign.data(), nj);
  arr("kComplianceJoint", cj.data(), static_cast<Eigen::Index>(cj.size()));
  arr("kComplianceSet", cset.data(), static_cast<Eigen::Index>(cset.size()));
  arr("kComplianceTorque", ctorque.data(), static_cast<Eigen::Index>(ctorque.size()));
  arr("kJointMass", mass.data(), nj);
  arr("kJointCom", com.data(), 3 * nj);
  arr("kJointTorqueScale", torque_scale.data(), nj);
  arr("kGravity", cs.gravity().data(), 3);
  arr("kParameters", c.parameters.data(), cs.size());
  arr("kNominalRegistered", c.nominal_registered.data(), cs.size());
  const JointVector lo = c.robot.lower_limits(), up = c.robot.upper_limits(), ref = c.robot.reference();
  arr("kLowerLimits", lo.data(), nj);
  arr("kUpperLimits", up.data(), nj);
  arr("kReferencePosture", ref.data(), nj);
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

}  // namespace pa10::io
