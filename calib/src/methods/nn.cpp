// Calibration method "nn": Method II (network) (pa10/calib/method.hpp).
#include "pa10/calib/method.hpp"

#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/residual.hpp"
#include "pa10/compensator/errors.hpp"
#include "method_util.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <random>

namespace pa10::calib {
namespace {

/// The residual model's GP as the network's teacher (NetworkTeacher::kResidual): the samples
/// the network trains on, and per sample the pose it stands for (`groups`). The GP is the one
/// the residual method fits on these measurements (the fold's, where the cross-validation has
/// fitted it already); its posterior mean labels each measured pose and the poses near it.
std::vector<Measurement> taught_samples(const MethodContext& ctx, const KinematicModel& model, const std::vector<Measurement>& mt,
                                        std::vector<int>& groups) {
  const CalibrateOptions& o = ctx.options;
  const Calibration* same = done_in_fold(ctx, "residual");
  const ResidualModel* fitted = same && same->residual ? &*same->residual : nullptr;
  std::optional<ResidualModel> own;
  if (!fitted) {
    ResidualOptions ro = o.residual;
    ro.loss = o.lm.loss;
    own = fit_residual(model, ctx.primary, ro);
    fitted = &*own;
  }
  const ResidualField f = make_residual_field(*fitted, model);
  const ChainStructure s = model.structure();
  const Eigen::Index nj = model.joints();
  const JointVector lower = ctx.robot.lower_limits(), upper = ctx.robot.upper_limits();
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> spread(0.0, o.network_teacher_sigma_rad);
  const auto label = [&](Measurement& x) {
    const Vector3d p = model.position(x.q_rad);
    x.p_tracker_m = p + f.evaluate(x.q_rad, p);
  };
  std::vector<Measurement> out;
  out.reserve(mt.size() * static_cast<std::size_t>(1 + o.network_teacher_samples));
  groups.clear();
  for (std::size_t i = 0; i < mt.size(); ++i) {
    for (int k = 0; k <= o.network_teacher_samples; ++k) {
      Measurement x = mt[i];
      if (k > 0) {
        // A prismatic joint (a track) and a locked one stay as measured.
        for (Eigen::Index j = 0; j < nj; ++j) {
          const JointStructure& js = s.joint(static_cast<int>(j));
          if (js.locked || js.type == JointType::kPrismatic) continue;
          x.q_rad[j] = std::clamp(x.q_rad[j] + spread(rng), lower[j], upper[j]);
        }
      }
      label(x);
      out.push_back(x);
      groups.push_back(static_cast<int>(i));
    }
  }
  return out;
}

class NetworkMethod final : public CalibrationMethod {
 public:
  std::string name() const override { return "nn"; }
  std::string label() const override { return "Method II (network)"; }
  void fit(const MethodContext& ctx, Calibration& c) const override;
};

void NetworkMethod::fit(const MethodContext& ctx, Calibration& c) const {
  const FitResult& geo = ctx.geometric;
  const std::vector<Measurement>& m = ctx.primary;
  const CalibrateOptions& o = ctx.options;
  const auto& say = ctx.say;
  const KinematicModel model = geo.model();
  int excluded = 0;
  // Not trained on: the kinematic model's gross errors (factor x the median error). The geometric
  // stage's flags are not used: where non-geometric errors dominate (what the network is for) and
  // the poses are sparse in joint space, its local test cannot tell them from the measurement's
  // (a UR5e twin's compliance error lost the network its training poses).
  const std::vector<Measurement> mt = without_gross_errors(model, m, o.residual.outlier_factor, &excluded);
  const bool pos = o.network_input == NetworkInput::kPosition;
  const std::string input = to_string(o.network_input), loss = to_string(o.network_loss);
  const Eigen::Index nj = model.joints();
  TrainOptions ts = o.train;
  const bool taught = o.network_teacher == NetworkTeacher::kResidual;
  const std::vector<Measurement> samples = taught ? taught_samples(ctx, model, mt, ts.groups) : mt;
  if (taught) {
    say("network: the residual model teaches " + std::to_string(samples.size()) + " samples (" + std::to_string(mt.size()) +
        " measured poses, " + std::to_string(o.network_teacher_samples) + " near each, joints spread by " +
        std::to_string(o.network_teacher_sigma_rad) + " rad)");
  }
  Eigen::MatrixXd X(samples.size(), pos ? 3 : nj), Y(samples.size(), nj);
  double worst = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    double res = 0;
    const JointVector dq = joint_correction_target(model, samples[i], &res);
    worst = std::max(worst, res);
    Y.row(i) = dq.transpose();
    if (pos) {
      X.row(i) = samples[i].p_tracker_m.transpose();
    } else {
      X.row(i) = samples[i].q_rad.transpose();
    }
  }
  ts.seed = o.seed;
  ts.hidden = kHidden;
  const bool tip_loss = o.network_loss == NetworkLoss::kTip;
  TrainResult tr;
  if (tip_loss) {
    TipTargets tt;
    tt.E.resize(static_cast<Eigen::Index>(samples.size()), 3);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      Vector3d p;
      JointJacobian J;
      model.position_and_jacobian(samples[i].q_rad, p, J);
      tt.J.push_back(J);
      tt.E.row(static_cast<Eigen::Index>(i)) = (samples[i].p_tracker_m - p).transpose();
    }
    tr = train_network_tip(X, Y, tt, input, ts);
  } else {
    tr = train_network(X, Y, input, ts);
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "network (%s input, %d-%d-%d, %s loss): %d epochs, best at %d, weight decay %g, validation RMSE %.4f %s, "
                "%.2f s",
                input.c_str(), static_cast<int>(X.cols()), ts.hidden, static_cast<int>(Y.cols()), loss.c_str(), tr.epochs,
                tr.best_epoch, tr.weight_decay, tr.validation_rmse * 1e3, tip_loss ? "mm per axis" : "mrad", tr.seconds);
  say(line);
  c.network = tr.weights;
  NetworkSummary ns;
  ns.input = input;
  ns.loss = loss;
  ns.teacher = to_string(o.network_teacher);
  ns.teacher_samples = taught ? o.network_teacher_samples : 0;
  ns.teacher_sigma_rad = taught ? o.network_teacher_sigma_rad : 0.0;
  ns.epochs = tr.epochs;
  ns.best_epoch = tr.best_epoch;
  ns.weight_decay = tr.weight_decay;
  ns.dropped_inputs = tr.dropped_inputs;
  ns.refit_on_all = ts.refit_on_all;
  if (tip_loss) {
    ns.train_rmse_tip_mm = tr.train_rmse * 1e3;
    ns.validation_rmse_tip_mm = tr.validation_rmse * 1e3;
  } else {
    ns.train_rmse_rad = tr.train_rmse;
    ns.validation_rmse_rad = tr.validation_rmse;
  }
  ns.n_train = static_cast<int>(tr.n_train);
  ns.n_validation = static_cast<int>(tr.n_validation);
  ns.excluded = excluded;
  ns.seed = o.seed;
  ns.seconds = tr.seconds;
  ns.target_solve_worst_residual_m = worst;
  c.fit.network = ns;
}

}  // namespace

const CalibrationMethod& network_method() {
  static const NetworkMethod m;
  return m;
}

}  // namespace pa10::calib
