#pragma once
/// @file observability.hpp
/// Observability indices of a set of measuring postures (docs/observability.md).
///
/// B is the stacked 3m x n parameter Jacobian over the parameters of interest. Its columns are
/// scaled by a *fixed* ColumnScaling (so that indices of different point sets compare): each
/// column divided by its RMS norm per point over a reference set, s_c = sqrt(sum_i |B_ic|^2 / m_ref).
/// With sigma_1 >= ... >= sigma_n the singular values of the scaled B:
///   O1 = (sigma_1 ... sigma_n)^(1/n) / sqrt(m)   (Borm & Menq; the paper's OI, Eq. 7)
///   O2 = sigma_n / sigma_1                       (inverse condition number, Driels & Pathre)
///   O3 = sigma_n                                 (minimum singular value, Nahvi)
///   O4 = sigma_n^2 / sigma_1                     (noise amplification index, Nahvi & Hollerbach)
#include "pa10/compensator/kinematics.hpp"

#include <Eigen/Dense>

#include <vector>

namespace pa10::calib {

struct ColumnScaling {
  std::vector<int> params;  ///< parameter indices (columns of B), in order
  Eigen::VectorXd scale;    ///< divisor per column
};

/// RMS-per-point column norms of B over `reference` postures for `params`.
ColumnScaling column_scaling(const KinematicModel& model, const std::vector<JointVector>& reference,
                             const std::vector<int>& params);

/// The scaled stacked Jacobian (3m x n).
Eigen::MatrixXd scaled_jacobian(const KinematicModel& model, const std::vector<JointVector>& q,
                                const ColumnScaling& s);

struct ObservabilityIndices {
  Eigen::VectorXd singular_values;  ///< descending
  int effective_rank = 0;           ///< sigma_i > relative_threshold * sigma_1
  double relative_threshold = 1e-3;
  double O1 = 0, O2 = 0, O3 = 0, O4 = 0;
  std::size_t points = 0;
};

/// Indices from the singular values of a (scaled) B with `rows` = 3m rows.
ObservabilityIndices indices_from_singular_values(const Eigen::VectorXd& sv, std::size_t points,
                                                  double relative_threshold = 1e-3);
ObservabilityIndices observability(const KinematicModel& model, const std::vector<JointVector>& q,
                                   const ColumnScaling& s, double relative_threshold = 1e-3);

/// The same over any stacked Jacobian of `points` postures (design_jacobian: several reflectors,
/// a probe's orientation; rows per posture need not be 3): the RMS-per-point column norms, the
/// scaled columns, the indices.
ColumnScaling column_scaling(const Eigen::MatrixXd& B, std::size_t points, const std::vector<int>& params);
Eigen::MatrixXd scaled_columns(const Eigen::MatrixXd& B, const ColumnScaling& s);
ObservabilityIndices observability(const Eigen::MatrixXd& B_scaled, std::size_t points, double relative_threshold = 1e-3);
/// O1 only, fast path for optimisers (small fixed workspaces reused by the caller).
double observability_index(const Eigen::MatrixXd& B_scaled, std::size_t points);

}  // namespace pa10::calib
