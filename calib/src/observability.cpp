#include "pa10/calib/observability.hpp"

#include <Eigen/SVD>

#include <cmath>

namespace pa10::calib {

ColumnScaling column_scaling(const KinematicModel& model, const std::vector<JointVector>& reference,
                             const std::vector<int>& params) {
  ColumnScaling s;
  s.params = params;
  s.scale = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(params.size()));
  Vector3d p;
  ParamJacobian J;
  for (const auto& q : reference) {
    model.parameter_jacobian(q, p, J);
    for (std::size_t k = 0; k < params.size(); ++k) s.scale[k] += J.col(params[k]).squaredNorm();
  }
  for (Eigen::Index k = 0; k < s.scale.size(); ++k) {
    s.scale[k] = std::sqrt(s.scale[k] / static_cast<double>(std::max<std::size_t>(1, reference.size())));
    if (!(s.scale[k] > 0)) s.scale[k] = 1.0;
  }
  return s;
}

Eigen::MatrixXd scaled_jacobian(const KinematicModel& model, const std::vector<JointVector>& q, const ColumnScaling& s) {
  Eigen::MatrixXd B(3 * q.size(), s.params.size());
  Vector3d p;
  ParamJacobian J;
  for (std::size_t i = 0; i < q.size(); ++i) {
    model.parameter_jacobian(q[i], p, J);
    for (std::size_t k = 0; k < s.params.size(); ++k) B.block<3, 1>(3 * i, k) = J.col(s.params[k]) / s.scale[k];
  }
  return B;
}

ObservabilityIndices indices_from_singular_values(const Eigen::VectorXd& sv, std::size_t points, double rel) {
  ObservabilityIndices o;
  o.singular_values = sv;
  o.points = points;
  o.relative_threshold = rel;
  const Eigen::Index n = sv.size();
  if (n == 0 || points == 0) return o;
  const double s1 = sv[0], sn = sv[n - 1];
  for (Eigen::Index i = 0; i < n; ++i) o.effective_rank += sv[i] > rel * s1;
  double logsum = 0;
  for (Eigen::Index i = 0; i < n; ++i) logsum += std::log(std::max(sv[i], 1e-300));
  o.O1 = std::exp(logsum / static_cast<double>(n)) / std::sqrt(static_cast<double>(points));
  o.O2 = s1 > 0 ? sn / s1 : 0;
  o.O3 = sn;
  o.O4 = s1 > 0 ? sn * sn / s1 : 0;
  return o;
}

ObservabilityIndices observability(const KinematicModel& model, const std::vector<JointVector>& q,
                                   const ColumnScaling& s, double rel) {
  const Eigen::MatrixXd B = scaled_jacobian(model, q, s);
  Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(B).singularValues();
  // With fewer rows than columns the missing singular values are zero.
  if (sv.size() < static_cast<Eigen::Index>(s.params.size())) {
    Eigen::VectorXd full = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(s.params.size()));
    full.head(sv.size()) = sv;
    sv = full;
  }
  return indices_from_singular_values(sv, q.size(), rel);
}

double observability_index(const Eigen::MatrixXd& B, std::size_t points) {
  if (B.rows() < B.cols()) return 0.0;  // some singular value is zero
  // Product of singular values = sqrt(det(B^T B)); LDLT of the n x n Gram matrix is far cheaper
  // than an SVD and exact enough for a fitness (log-sum of the pivots).
  const Eigen::MatrixXd G = B.transpose() * B;
  const Eigen::LLT<Eigen::MatrixXd> llt(G);
  if (llt.info() != Eigen::Success) return 0.0;
  const auto& L = llt.matrixLLT();
  double logdet = 0;  // log det(G) = 2 sum log L_ii; prod sigma = sqrt(det G)
  for (Eigen::Index i = 0; i < L.rows(); ++i) {
    if (!(L(i, i) > 0)) return 0.0;
    logdet += 2.0 * std::log(L(i, i));
  }
  const double n = static_cast<double>(B.cols());
  return std::exp(0.5 * logdet / n) / std::sqrt(static_cast<double>(points));
}

ColumnScaling column_scaling(const Eigen::MatrixXd& B, std::size_t points, const std::vector<int>& params) {
  ColumnScaling s;
  s.params = params;
  s.scale = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(params.size()));
  for (std::size_t k = 0; k < params.size(); ++k) {
    s.scale[static_cast<Eigen::Index>(k)] = std::sqrt(B.col(params[k]).squaredNorm() / static_cast<double>(std::max<std::size_t>(1, points)));
    if (!(s.scale[static_cast<Eigen::Index>(k)] > 0)) s.scale[static_cast<Eigen::Index>(k)] = 1.0;
  }
  return s;
}

Eigen::MatrixXd scaled_columns(const Eigen::MatrixXd& B, const ColumnScaling& s) {
  Eigen::MatrixXd out(B.rows(), static_cast<Eigen::Index>(s.params.size()));
  for (std::size_t k = 0; k < s.params.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = B.col(s.params[k]) / s.scale[static_cast<Eigen::Index>(k)];
  return out;
}

ObservabilityIndices observability(const Eigen::MatrixXd& B, std::size_t points, double rel) {
  Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(B).singularValues();
  if (sv.size() < B.cols()) {
    Eigen::VectorXd full = Eigen::VectorXd::Zero(B.cols());
    full.head(sv.size()) = sv;
    sv = full;
  }
  return indices_from_singular_values(sv, points, rel);
}

}  // namespace pa10::calib
