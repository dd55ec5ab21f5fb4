#include "pa10/calib/pipeline.hpp"

#include "pa10/compensator/errors.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace pa10::calib {
namespace {

FitSummary summary_of(const FitResult& f) {
  FitSummary s;
  const auto& t = parameter_table();
  for (int i : f.identifiability.unidentifiable) s.unidentifiable.push_back(t[i].name);
  s.iterations = f.iterations;
  s.termination = f.termination;
  s.seconds = f.seconds;
  s.rms_before_mm = f.before.rms_m * 1e3;
  s.mean_before_mm = f.before.mean_m * 1e3;
  s.rms_after_mm = f.after.rms_m * 1e3;
  s.mean_after_mm = f.after.mean_m * 1e3;
  s.max_after_mm = f.after.max_m * 1e3;
  s.candidates = static_cast<int>(f.identifiability.candidates.size());
  s.effective_rank = f.identifiability.effective_rank;
  s.relative_threshold = f.identifiability.relative_threshold;
  const auto& sv = f.identifiability.singular_values;
  s.singular_values_scaled.assign(sv.data(), sv.data() + sv.size());
  return s;
}

}  // namespace

Calibration nominal_calibration(const RobotDescription& robot, const std::vector<Measurement>& m) {
  Calibration c;
  c.robot = robot;
  c.method = "nominal";
  c.nominal_registered = register_base(robot.nominal_parameters(), m);
  c.parameters = c.nominal_registered;
  c.fit.mean_after_mm = model_errors(KinematicModel(c.parameters), m).mean_m * 1e3;
  return c;
}

Calibration calibrate(const RobotDescription& robot, const std::vector<Measurement>& m,
                      const CalibrateOptions& o) {
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  if (o.method != "geometric" && o.method != "method1" && o.method != "nn") {
    throw Error("unknown method '" + o.method + "' (geometric, method1, nn)");
  }
  Calibration c;
  c.robot = robot;
  c.method = o.method;
  c.nominal_registered = register_base(robot.nominal_parameters(), m);
  say("registration: mean error of the registered nominal model " +
      std::to_string(model_errors(KinematicModel(c.nominal_registered), m).mean_m * 1e3) + " mm");
  const FitResult geo = calibrate_geometric(robot, m, o.lm);
  say("geometric: " + std::to_string(geo.identifiability.identifiable.size()) + " of 37 parameters identifiable, mean error " +
      std::to_string(geo.after.mean_m * 1e3) + " mm (" + std::to_string(geo.iterations) + " iterations)");
  c.fit.geometric = summary_of(geo);
  c.parameters = geo.parameters;
  c.identified = geo.identified;
  if (o.method == "method1") {
    const FitResult m1 = calibrate_method1(geo, m, o.lm);
    say("method1: " + std::to_string(m1.identifiability.identifiable.size()) + " of 68 parameters identifiable, mean error " +
        std::to_string(m1.after.mean_m * 1e3) + " mm");
    c.fit.method1 = summary_of(m1);
    c.parameters = m1.parameters;
    c.identified = m1.identified;
  } else if (o.method == "nn") {
    const KinematicModel model(geo.parameters);
    const bool pos = o.network_input == "position";
    if (!pos && o.network_input != "joints") throw Error("unknown network input '" + o.network_input + "' (position, joints)");
    Eigen::MatrixXd X(m.size(), pos ? 3 : kNumJoints), Y(m.size(), kNumJoints);
    double worst = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      double res = 0;
      const Vector7d dq = joint_correction_target(model, m[i], &res);
      worst = std::max(worst, res);
      Y.row(i) = dq.transpose();
      if (pos) {
        X.row(i) = m[i].p_tracker_m.transpose();
      } else {
        X.row(i) = m[i].q_rad.transpose();
      }
    }
    TrainSettings ts = o.train;
    ts.seed = o.seed;
    ts.hidden = kHidden;
    const TrainResult tr = train_network(X, Y, o.network_input, ts);
    say("network (" + o.network_input + " input, 3-" + std::to_string(ts.hidden) + "-7): " + std::to_string(tr.epochs) +
        " epochs, best at " + std::to_string(tr.best_epoch) + ", validation RMSE " +
        std::to_string(tr.validation_rmse * 1e3) + " mrad, " + std::to_string(tr.seconds) + " s");
    c.network = tr.weights;
    NetworkSummary ns;
    ns.input = o.network_input;
    ns.epochs = tr.epochs;
    ns.best_epoch = tr.best_epoch;
    ns.train_rmse_rad = tr.train_rmse;
    ns.validation_rmse_rad = tr.validation_rmse;
    ns.n_train = static_cast<int>(tr.n_train);
    ns.n_validation = static_cast<int>(tr.n_validation);
    ns.seed = o.seed;
    ns.seconds = tr.seconds;
    ns.target_solve_worst_residual_m = worst;
    c.fit.network = ns;
  }
  return c;
}

Vector3d predict(const CompensatorParams& p, const Vector7d& q) {
  if (p.input == NetworkInput::kJoints) return p.model.position(q + p.net_joints.evaluate(q));
  if (p.input == NetworkInput::kPosition) {
    // x = model(q + dq(x)): fixed point, contraction for small corrections.
    Vector3d x = p.model.position(q);
    for (int i = 0; i < 5; ++i) x = p.model.position(q + p.net_position.evaluate(x));
    return x;
  }
  return p.model.position(q);
}

std::vector<Correction> correct_targets(const CompensatorParams& p, const std::vector<Vector3d>& targets) {
  CompensatorParams offline = p;
  offline.settings.max_step_rad = std::numeric_limits<double>::infinity();
  std::vector<Correction> out;
  out.reserve(targets.size());
  for (const auto& t : targets) {
    CompensatorWorkspace w;  // each target independent: cold start from the reference posture
    Correction c{};
    c.status = correct(offline, w, t, c.q_rad);
    out.push_back(c);
  }
  return out;
}

}  // namespace pa10::calib
