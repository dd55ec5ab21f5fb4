#pragma once
/// @file model_data.hpp
/// What a calibration file carries of the learned models, as data: the Method II network's
/// weights and the residual model (a Gaussian process in joint space). Training and offline
/// prediction live in calib/ (network.hpp, residual.hpp); here is only what a program that
/// loads a calibration needs to evaluate it or hand it to the compensator.
#include "pa10/compensator/kinematics.hpp"
#include "pa10/compensator/residual.hpp"

#include <Eigen/Dense>

#include <string>

namespace pa10::io {

/// The In-H-7 network of Method II (tanh hidden layer, linear output, normalised in and out).
struct NetworkWeights {
  std::string input = "position";  ///< "position" (x, y, z in m, tracker frame) or "joints" (rad)
  std::string activation = "tanh";
  Eigen::MatrixXd W1;  ///< H x In
  Eigen::VectorXd b1;  ///< H
  Eigen::MatrixXd W2;  ///< 7 x H
  Eigen::VectorXd b2;  ///< 7
  Eigen::VectorXd in_mean, in_scale, out_mean, out_scale;
  int inputs() const { return static_cast<int>(W1.cols()); }
  int hidden() const { return static_cast<int>(W1.rows()); }
  Eigen::VectorXd evaluate(const Eigen::VectorXd& x) const;
};

/// The residual model: measured(q) - model(q) ~ GP on the features f(q) (docs/residual-model.md).
struct ResidualModel {
  ResidualInputs inputs;
  Eigen::VectorXd inverse_length;  ///< per input (1 / length scale)
  double signal_std_m = 0;         ///< sf: prior standard deviation of the residual per axis
  double noise_std_m = 0;          ///< sn: what the model attributes to noise per axis
  Eigen::MatrixXd support_q;       ///< N x 7 support poses [rad] (the loop's)
  Eigen::MatrixXd data_q;          ///< all fitted poses when they are more than the support (else empty)
  Eigen::MatrixXd alpha;           ///< N x 3 weights times sf^2 [m]; empty: data region only
  double coverage_radius = 0;      ///< in length scales (ResidualField)
  int excluded = 0;                ///< poses left out as outliers
  int iterations = 0;
  double log_marginal_likelihood = 0;
  /// A residual model over the joints and time (offline only, `predict` with a time): the
  /// acquisition time in `time_column` is an input beside f(q), with its own inverse length
  /// scale; support_t the support poses' times. Empty time_column: the joint-space model.
  std::string time_column;
  double time_inverse_length = 0;
  Eigen::VectorXd support_t;
  bool has_mean() const { return alpha.size() > 0; }
  bool temporal() const { return !time_column.empty(); }
};

/// The features f(q) of the poses Q (rows), one row each.
Eigen::MatrixXd feature_matrix(const ResidualInputs& in, const KinematicModel& model, const Eigen::MatrixXd& Q);

/// The real-time form (throws pa10::Error if the model does not fit kResidualMaxSupport).
ResidualField make_residual_field(const ResidualModel& r, const KinematicModel& model);

}  // namespace pa10::io
