// Calibration method "nn": Method II (network) (pa10/calib/method.hpp).
#include "pa10/calib/method.hpp"

#include "pa10/calib/pipeline.hpp"
#include "pa10/compensator/errors.hpp"
#include "method_util.hpp"

#include <algorithm>
#include <cstdio>

namespace pa10::calib {
namespace {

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
  Eigen::MatrixXd X(mt.size(), pos ? 3 : nj), Y(mt.size(), nj);
  double worst = 0;
  for (std::size_t i = 0; i < mt.size(); ++i) {
    double res = 0;
    const JointVector dq = joint_correction_target(model, mt[i], &res);
    worst = std::max(worst, res);
    Y.row(i) = dq.transpose();
    if (pos) {
      X.row(i) = mt[i].p_tracker_m.transpose();
    } else {
      X.row(i) = mt[i].q_rad.transpose();
    }
  }
  TrainOptions ts = o.train;
  ts.seed = o.seed;
  ts.hidden = kHidden;
  const bool tip_loss = o.network_loss == NetworkLoss::kTip;
  TrainResult tr;
  if (tip_loss) {
    TipTargets tt;
    tt.E.resize(static_cast<Eigen::Index>(mt.size()), 3);
    for (std::size_t i = 0; i < mt.size(); ++i) {
      Vector3d p;
      JointJacobian J;
      model.position_and_jacobian(mt[i].q_rad, p, J);
      tt.J.push_back(J);
      tt.E.row(static_cast<Eigen::Index>(i)) = (mt[i].p_tracker_m - p).transpose();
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
