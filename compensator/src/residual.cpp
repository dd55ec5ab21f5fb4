#include "pa10/compensator/residual.hpp"

namespace pa10 {

Vector3d ResidualField::evaluate(const JointVector& q, const Vector3d& x_model, double* distance) const noexcept {
  if (z.rows() == 0) {
    if (distance) *distance = 0.0;
    return Vector3d::Zero();
  }
  Inputs f(inverse_length.size());
  inputs.features(q, x_model, f);
  const Inputs s = f.cwiseProduct(inverse_length);
  SupportVector d2 = SupportVector::Zero(z.rows());
  for (Eigen::Index c = 0; c < s.size(); ++c) d2.array() += (z.col(c).array() - static_cast<float>(s[c])).square();
  if (distance) *distance = std::sqrt(static_cast<double>(d2.minCoeff()));
  if (!has_mean) return Vector3d::Zero();
  const SupportVector k = (-0.5f * d2.array()).exp().matrix();
  return alpha.transpose() * k.cast<double>();
}

}  // namespace pa10
