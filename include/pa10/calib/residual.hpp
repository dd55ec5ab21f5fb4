#pragma once
/// @file residual.hpp
/// The residual model (docs/residual-model.md): a Gaussian process, in the joint space, of the
/// error the calibrated kinematic model leaves at the measurements,
///     measured(q) - model(q) ~ GP(0, sf^2 exp(-|W (f(q) - f(q'))|^2 / 2)) + N(0, sn^2 I),
/// one process per tracker axis with shared hyperparameters. f(q): sin and cos of every joint
/// that varies in the data (a joint that does not move is no input, never a scaled noise), and
/// the model's position. The hyperparameters (one inverse length scale per input, sf, sn) are
/// the maximum of the log marginal likelihood (RPROP on their logarithms, analytic gradient),
/// so no held-out split is spent on them and a fit is deterministic.
///
/// Evaluated in the loop by pa10::ResidualField (compensator/residual.hpp); here: the fit, the
/// offline prediction with its uncertainty, and the data region for calibrations without one.
#include "pa10/calib/identification.hpp"
#include "pa10/calib/io_types.hpp"
#include "pa10/io/model_data.hpp"
#include "pa10/compensator/kinematics.hpp"
#include "pa10/compensator/residual.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <vector>

namespace pa10::calib {

struct ResidualOptions {
  bool position_input = true;          ///< the model's position is an input beside sin/cos(q)
  double varying_threshold_rad = 1e-3; ///< joints whose standard deviation is below: no input
  int max_iterations = 150;            ///< marginal-likelihood iterations
  double outlier_factor = 6.0;         ///< poses with |residual| > factor x median: not fitted
  double initial_length_joint = 0.7;   ///< on sin/cos (unitless)
  double initial_length_position_m = 0.5;
  /// Support poses the loop evaluates (at most kResidualMaxSupport): with more fitted poses, a
  /// subset of regressors on this many inducing poses (farthest-point sampling).
  int max_support = kResidualMaxSupport;
  /// The loss on the model's leave-one-out residuals (identification.hpp, Loss): a pose the others
  /// do not predict gets its noise variance divided by the loss's weight.
  Loss loss = Loss::kSquared;
  /// A model over the joints and time (offline: predictions at a time): the measurements'
  /// `pose_id` or `t_s` as one more input; empty: the joint-space model the loop evaluates.
  std::string time_column;
  double initial_length_time_fraction = 0.1;  ///< of the campaign's span
  /// Hyperparameters to start from (the joint-space model of the same residuals; its inputs must
  /// be the ones chosen here): fewer marginal-likelihood iterations. Null: the initial lengths.
  const io::ResidualModel* start = nullptr;
};

using io::ResidualModel;

/// The measurements without gross errors: those whose error under `model` exceeds `factor`
/// times the median error are left out (a learned model would bend everywhere near them).
/// The indices of those measurements (ascending).
std::vector<std::size_t> within_gross_error_limit(const KinematicModel& model, const std::vector<Measurement>& m, double factor);
std::vector<Measurement> without_gross_errors(const KinematicModel& model, const std::vector<Measurement>& m, double factor,
                                              int* excluded = nullptr);

/// Fit the residual model of `model` on the measurements. Deterministic. `rows` (optional) gets
/// every measurement's leave-one-out residual, standardised residual, loss weight and gross-error
/// flag (the kinematic model's gross errors, not fitted: weight 0).
ResidualModel fit_residual(const KinematicModel& model, const std::vector<Measurement>& m,
                           const ResidualOptions& s = {}, std::vector<RowFit>* rows = nullptr);

/// A temporal residual model's prediction at q and time t [m] (exact GP over every fitted pose;
/// offline). Throws pa10::Error for a joint-space model.
Vector3d temporal_residual(const ResidualModel& r, const KinematicModel& model, const JointVector& q, double t);

/// The data region only (no mean): sin/cos of the joints that vary, a length scale of
/// `length` on them; used for the coverage status of calibrations without a residual model.
ResidualModel data_region(const std::vector<Measurement>& m, double length = 0.5,
                          double varying_threshold_rad = 1e-3);

/// The largest distance [length scales] of a calibration pose to the nearest support pose other
/// than itself: the coverage radius.
double coverage_radius(const ResidualModel& r, const KinematicModel& model);

using io::make_residual_field;

/// Offline prediction with the posterior standard deviation (per axis, without noise).
class ResidualPredictor {
 public:
  ResidualPredictor(const ResidualModel& r, const KinematicModel& model);
  struct Result {
    Vector3d residual_m = Vector3d::Zero();
    double sigma_m = 0;     ///< posterior standard deviation per axis
    double distance = 0;    ///< to the nearest support pose [length scales]
    bool covered = true;    ///< distance <= coverage radius
  };
  Result operator()(const JointVector& q) const;

 private:
  ResidualModel r_;
  KinematicModel model_;
  ResidualField field_;
  Eigen::MatrixXd Z_;  ///< scaled support inputs
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::LDLT<Eigen::MatrixXd> sor_;
  bool sor_ready_ = false;
};

/// Predicted 1-sigma position uncertainty per axis of a calibration at each q [m]: the residual
/// model's posterior standard deviation when there is one, else the parameter covariance
/// propagated through the parameter Jacobian (sqrt(trace(J C J^T) / 3)); 0 if neither is known.
std::vector<double> predicted_sigma_m(const Calibration& c, const std::vector<JointVector>& q);


}  // namespace pa10::calib
