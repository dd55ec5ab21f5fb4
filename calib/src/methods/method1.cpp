// Calibration method "method1": Method I (+ transmission, compliance) (pa10/calib/method.hpp).
#include "pa10/calib/method.hpp"

#include "pa10/calib/pipeline.hpp"
#include "method_util.hpp"

namespace pa10::calib {
namespace {

class Method1 final : public CalibrationMethod {
 public:
  std::string name() const override { return "method1"; }
  std::string label() const override { return "Method I (+ transmission, compliance)"; }
  bool estimates_non_geometric() const override { return true; }
  void fit(const MethodContext& ctx, Calibration& c) const override;
};

void Method1::fit(const MethodContext& ctx, Calibration& c) const {
  const FitResult& geo = ctx.geometric;
  const std::vector<Measurement>& m = ctx.measurements;
  const CalibrateOptions& o = ctx.options;
  const auto& say = ctx.say;
  const FitResult m1 = calibrate_method1(geo, m, o.lm);
  say("method1: " + std::to_string(m1.identifiability.identifiable.size()) + " of " + std::to_string(m1.structure.size()) + " parameters identifiable, mean error " +
      std::to_string(m1.after.mean * 1e3) + " mm");
  c.fit.method1 = summary_of(m1);
  c.parameters = m1.parameters;
  c.identified = m1.identified;
  c.tool = m1.tool;
  c.drift = m1.drift;
  ctx.rows = m1.rows;
  ctx.rows_model = "method1";
  c.parameter_std = m1.parameter_std;
  c.parameter_covariance = m1.covariance;
}

}  // namespace

const CalibrationMethod& method1_method() {
  static const Method1 m;
  return m;
}

}  // namespace pa10::calib
