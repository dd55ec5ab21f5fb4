// Calibration method "residual": residual model (GP) (pa10/calib/method.hpp).
#include "pa10/calib/method.hpp"

#include "pa10/calib/pipeline.hpp"
#include "method_util.hpp"

#include <algorithm>
#include <chrono>

namespace pa10::calib {
namespace {

class ResidualMethod final : public CalibrationMethod {
 public:
  std::string name() const override { return "residual"; }
  std::string label() const override { return "residual model (GP)"; }
  void fit(const MethodContext& ctx, Calibration& c) const override;
};

void ResidualMethod::fit(const MethodContext& ctx, Calibration& c) const {
  const FitResult& geo = ctx.geometric;
  const std::vector<Measurement>& m = ctx.primary;
  const CalibrateOptions& o = ctx.options;
  const auto& say = ctx.say;
  const auto t0 = std::chrono::steady_clock::now();
  const KinematicModel model = geo.model();
  ResidualOptions ro = o.residual;
  ro.loss = o.lm.loss;
  std::vector<RowFit> loo;
  ResidualModel r = fit_residual(model, m, ro, &loo);
  const int down = static_cast<int>(std::count_if(loo.begin(), loo.end(), [](const RowFit& x) { return x.weight < 1; }));
  const int gross = static_cast<int>(std::count_if(loo.begin(), loo.end(), [](const RowFit& x) { return x.gross; }));
  say("residual model: " + to_string(ro.loss) + " loss on its leave-one-out residuals: " + std::to_string(down) + " of " +
      std::to_string(m.size()) + " measurements down-weighted, " + std::to_string(gross) + " flagged as gross errors");
  ctx.rows = std::move(loo);
  ctx.rows_model = "residual (leave-one-out)";
  ResidualSummary rs;
  rs.base = "geometric";
  rs.support = static_cast<int>(r.support_q.rows());
  rs.excluded = r.excluded;
  rs.iterations = r.iterations;
  rs.inputs = r.inputs.count();
  rs.signal_std_mm = r.signal_std_m * 1e3;
  rs.noise_std_mm = r.noise_std_m * 1e3;
  rs.log_marginal_likelihood = r.log_marginal_likelihood;
  rs.seconds = seconds_since(t0);
  const ResidualField f = make_residual_field(r, model);
  double sum = 0;
  for (const auto& x : m) {
    const Vector3d p = model.position(x.q_rad);
    sum += (p + f.evaluate(x.q_rad, p) - x.p_tracker_m).norm();
  }
  rs.train_mean_mm = sum / static_cast<double>(m.size()) * 1e3;
  say("residual model: " + std::to_string(rs.inputs) + " inputs, " + std::to_string(rs.support) + " support poses (" +
      std::to_string(rs.excluded) + " left out as outliers), signal " + mm(r.signal_std_m) + ", noise " +
      mm(r.noise_std_m) + " per axis, " + std::to_string(rs.iterations) + " iterations, " + std::to_string(rs.seconds) +
      " s; mean error on the measurements " + std::to_string(rs.train_mean_mm) + " mm");
  c.residual = std::move(r);
  c.fit.residual = rs;
}

}  // namespace

const CalibrationMethod& residual_method() {
  static const ResidualMethod m;
  return m;
}

}  // namespace pa10::calib
