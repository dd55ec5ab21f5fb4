#include "pa10/io/model_data.hpp"

#include "pa10/compensator/errors.hpp"

#include <string>

namespace pa10::io {

Eigen::VectorXd NetworkWeights::evaluate(const Eigen::VectorXd& x) const {
  const Eigen::VectorXd xn = (x - in_mean).cwiseQuotient(in_scale);
  const Eigen::VectorXd h = (W1 * xn + b1).array().tanh().matrix();
  return out_mean + out_scale.cwiseProduct(W2 * h + b2);
}

Eigen::MatrixXd feature_matrix(const ResidualInputs& in, const KinematicModel& model, const Eigen::MatrixXd& Q) {
  Eigen::MatrixXd F(Q.rows(), in.count());
  Eigen::VectorXd f(in.count());
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    const JointVector q = Q.row(i).transpose();
    in.features(q, in.position_used ? model.position(q) : Vector3d::Zero(), f);
    F.row(i) = f.transpose();
  }
  return F;
}

ResidualField make_residual_field(const ResidualModel& r, const KinematicModel& model) {
  if (r.temporal()) throw Error("residual model: a model over joints and time is offline only (the loop has no time)");
  ResidualField f;
  if (r.support_q.rows() == 0) return f;
  if (r.support_q.rows() > kResidualMaxSupport) {
    throw Error("residual model has " + std::to_string(r.support_q.rows()) + " support poses; this build holds " +
                std::to_string(kResidualMaxSupport) + " (PA10_RESIDUAL_MAX_SUPPORT)");
  }
  const Eigen::MatrixXd F = feature_matrix(r.inputs, model, r.support_q);
  const Eigen::MatrixXd A = r.has_mean() ? r.alpha : Eigen::MatrixXd::Zero(F.rows(), 3);
  if (!f.set(r.inputs, F, r.inverse_length, A, r.coverage_radius)) {
    throw Error("residual model: shapes do not match or values not finite");
  }
  return f;
}

}  // namespace pa10::io
