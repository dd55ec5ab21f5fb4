// Calibration method "residual": residual model (GP) (pa10/calib/method.hpp).
#include "pa10/calib/method.hpp"

#include "pa10/calib/pipeline.hpp"
#include "method_util.hpp"
#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <chrono>

namespace pa10::calib {

const CalibrationMethod& method1_method();  // methods/method1.cpp

namespace {

/// The residual GP of what `c`'s kinematic model (named `base`) leaves, added to `c`.
void fit_residual_on(const MethodContext& ctx, Calibration& c, const std::string& base) {
  const std::vector<Measurement>& m = ctx.primary;
  const CalibrateOptions& o = ctx.options;
  const auto& say = ctx.say;
  const auto t0 = std::chrono::steady_clock::now();
  const KinematicModel model = c.model();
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
  rs.base = base;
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

class ResidualMethod final : public CalibrationMethod {
 public:
  std::string name() const override { return "residual"; }
  std::string label() const override { return "residual model (GP)"; }
  void fit(const MethodContext& ctx, Calibration& c) const override { fit_residual_on(ctx, c, "geometric"); }
};

/// Method I (its transmission, compliance and wobble terms), and the residual GP of what it
/// leaves: the physical model carries what it can name, the GP the rest.
class Method1ResidualMethod final : public CalibrationMethod {
 public:
  std::string name() const override { return "method1_residual"; }
  std::string label() const override { return "Method I + residual model (GP)"; }
  bool estimates_non_geometric() const override { return true; }
  void fit(const MethodContext& ctx, Calibration& c) const override {
    method1_method().fit(ctx, c);
    fit_residual_on(ctx, c, "method1");
  }
};

/// The residual model over the joints and time: the joint-space model for the loop (as
/// "residual"), and beside it the same residuals modelled with the acquisition time as one more
/// input, for predictions at a time (a pose measured near others in time shares their state of
/// the cell: what the drift model's registration does not carry).
class ResidualTimeMethod final : public CalibrationMethod {
 public:
  std::string name() const override { return "residual_time"; }
  std::string label() const override { return "residual model over joints and time (GP)"; }
  bool needs_time() const override { return true; }
  void fit(const MethodContext& ctx, Calibration& c) const override {
    const CalibrateOptions& o = ctx.options;
    const std::string col = c.drift.active() ? c.drift.time_column : io::time_column_of(ctx.primary);
    if (o.drift.kind == DriftChoice::Kind::kOff) throw Error("residual_time: --drift off uses no time");
    if (col.empty()) throw Error("residual_time: the measurements carry no time (pose_id or t_s in every row)");
    const Calibration* same = done_in_fold(ctx, "residual");  // the joint-space model of the same fold, fitted already
    if (same && same->residual) {
      c.residual = same->residual;
      c.fit.residual = same->fit.residual;
    } else {
      ResidualMethod().fit(ctx, c);
    }
    const auto t0 = std::chrono::steady_clock::now();
    ResidualOptions ro = o.residual;
    ro.loss = o.lm.loss;
    ro.time_column = col;
    ro.start = &*c.residual;  // its hyperparameters the start: the time's length is what is new
    ro.max_iterations = std::max(1, o.residual.max_iterations / 2);
    c.temporal_residual = fit_residual(c.model(), ctx.primary, ro);
    const ResidualModel& r = *c.temporal_residual;
    ctx.say("residual model over joints and time: time length " + std::to_string(1.0 / r.time_inverse_length) + " " + col + ", signal " +
            mm(r.signal_std_m) + ", noise " + mm(r.noise_std_m) + " per axis, " + std::to_string(r.iterations) + " iterations, " +
            std::to_string(seconds_since(t0)) + " s");
  }
};

}  // namespace

const CalibrationMethod& residual_method() {
  static const ResidualMethod m;
  return m;
}

const CalibrationMethod& method1_residual_method() {
  static const Method1ResidualMethod m;
  return m;
}

const CalibrationMethod& residual_time_method() {
  static const ResidualTimeMethod m;
  return m;
}

}  // namespace pa10::calib
