#pragma once
/// @file identification.hpp
/// Geometric and Method I identification of any chain (the PA10: 37 and 68 parameters) by Levenberg-Marquardt with column scaling,
/// preceded by a rigid registration, with automatic identifiability analysis.
#include "pa10/calib/io_types.hpp"
#include "pa10/compensator/stats.hpp"
#include "pa10/compensator/kinematics.hpp"
#include "pa10/compensator/robot.hpp"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace pa10::calib {

/// Rigid registration (Umeyama, no scale) of the model's points onto the measured ones: returns
/// the model with the base pose replaced so that T_tracker_base best maps it onto the data.
KinematicModel register_base(const KinematicModel& start, const std::vector<Measurement>& m);

/// The summary (pa10::Summary) of |model(q) - measured| over a set [m].
Summary model_errors(const KinematicModel& model, const std::vector<Measurement>& m);
Summary error_stats(const std::vector<double>& errors_m);

/// How smooth the residuals of a model are across the workspace: for every measurement, the
/// residual (model - measured) is paired with that of its nearest neighbour (by measured
/// position). correlation = sum r_i . r_nn(i) / sum |r_i|^2: near 1 for a smooth error field a
/// richer model could still learn, near 0 for errors that change from pose to pose (noise,
/// repeatability).
struct ResidualStructure {
  double rms_per_axis_m = 0;
  double neighbour_distance_m = 0;  ///< mean distance to the nearest neighbour
  double neighbour_correlation = 0;
};
ResidualStructure residual_structure(const KinematicModel& model, const std::vector<Measurement>& m);

/// The unmodelled error as a smooth field: its correlogram (the correlation r_i . r_j / mean |r|^2
/// of residual pairs, in 50 mm bins of their distance) fitted, weighted by the pairs per bin, by
/// rho(d) = (1 - nugget) exp(-d^2 / (2 length^2)) (nugget: the share that is independent per pose).
/// Lengths from 100 mm (two bins; a shorter one is not told from the nugget) to 5 m; bins with
/// fewer than 10 pairs are left out; length_m = 0 when the best fit has nugget 1.
struct UnmodelledField {
  double rms_per_axis_m = 0;
  double length_m = 0;
  double nugget = 1;
  std::size_t pairs = 0;
};
UnmodelledField fit_unmodelled_field(const std::vector<Vector3d>& positions, const std::vector<Vector3d>& residuals);
/// fit_unmodelled_field of `model`'s residuals at the measured positions (tracker frame).
UnmodelledField estimate_unmodelled_field(const KinematicModel& model, const std::vector<Measurement>& m);

/// The stacked (3m x n) parameter Jacobian of `model` at the measurement postures.
Eigen::MatrixXd stacked_parameter_jacobian(const KinematicModel& model,
                                           const std::vector<JointVector>& q);

/// Column scaling used throughout (identification, observability): each column of the
/// stacked Jacobian divided by its Euclidean norm (Jacobi scaling), so that metre and radian
/// columns are compared on equal terms. Columns of norm 0 keep scale 1 (and are unidentifiable).
Eigen::VectorXd column_scales(const Eigen::MatrixXd& B);

struct Identifiability {
  std::vector<int> candidates;       ///< parameter indices analysed (the mask)
  std::vector<int> identifiable;     ///< kept free
  std::vector<int> unidentifiable;   ///< fixed at their start value
  Eigen::VectorXd singular_values;   ///< of the scaled Jacobian over the candidates, descending
  int effective_rank = 0;
  double relative_threshold = 0;     ///< sigma_i / sigma_max below this counts as zero
};

/// Which of the parameters in `mask` the postures can identify: SVD of the column-scaled
/// stacked Jacobian gives the rank r (singular values above `relative_threshold` * sigma_max);
/// a column-pivoted QR picks the r best-conditioned columns; the rest are unidentifiable.
Identifiability analyse_identifiability(const KinematicModel& model, const std::vector<JointVector>& q,
                                        const ParamMask& mask, double relative_threshold = 1e-4);

struct LmOptions {
  int max_iterations = 100;
  double function_tolerance = 1e-12;  ///< relative cost decrease to stop at
  double step_tolerance = 1e-12;      ///< relative (scaled) step size to stop at
  double initial_mu = 1e-3;
  /// Identifiability threshold: scaled singular values below this x sigma_max count as zero
  /// (their parameters are fixed; LM takes no step along such directions).
  double relative_threshold = 1e-3;
  /// Gaussian prior (MAP) on the parameters with prior_std > 0, centred on the start values:
  /// adds prior_noise_m * (p - p_start) / prior_std as residual rows.
  ParamVector prior_std;  ///< empty or 0 entries: no prior
  double prior_noise_m = 0.0;
  /// Method I: 1-sigma prior of every non-geometric parameter around 0 [rad]; 0 = none.
  /// 5 mrad: several times the transmission error of a harmonic drive (arc-minutes) and the
  /// gravity deflection of a joint of this class (about 1-4 mrad), far below what fitting noise
  /// through a weakly observed harmonic produces (hundreds of mrad on real data).
  double nongeometric_prior_rad = 5e-3;
  /// Postures that decide which parameters are identifiable at all (the candidates a set was
  /// chosen from, or the robot's workspace); empty: the measured postures. A few measured poses
  /// must not decide it: with as many equations as parameters every column looks identifiable.
  std::vector<JointVector> design_postures;
  /// calibrate_geometric: use the description's tolerances (when it has them) as the prior, its
  /// `unmodelled` as the noise, and the workspace as the design (a regularised estimate from few
  /// poses). false: the unregularised fit of the paper.
  bool use_tolerances = true;
};

/// The prior of a geometric calibration: the description's tolerances per parameter (base
/// lengths and angles, every DH length and angle, the reflector), 0 without tolerances.
ParamVector geometric_prior_std(const RobotDescription& robot);
/// `n` postures drawn uniformly within the joint limits (seeded): the robot's workspace, for
/// deciding which parameters the arm can identify at all.
std::vector<JointVector> workspace_postures(const RobotDescription& robot, int n = 400, unsigned seed = 1);

struct FitResult {
  ChainStructure structure;      ///< of the fitted model
  ParamVector parameters;
  KinematicModel model() const { return KinematicModel(structure, parameters); }
  ParamMask identified;          ///< parameters that were estimated
  Identifiability identifiability;
  Summary before, after;      ///< on the fitted measurements
  int iterations = 0;
  bool converged = false;
  std::string termination;       ///< human message
  double seconds = 0;
};

/// Levenberg-Marquardt on the parameters of `mask` (minus the unidentifiable ones), from `start`.
/// Throws pa10::NumericalError (and returns nothing) if it does not converge.
FitResult fit_parameters(const KinematicModel& start, const std::vector<Measurement>& m,
                         const ParamMask& mask, const LmOptions& s = {});

/// The settings calibrate_geometric uses: `s`, plus (when the description has tolerances and
/// s.use_tolerances) the tolerances as the prior, `unmodelled` as the noise and the workspace as
/// the design, where `s` gives none of its own.
LmOptions geometric_settings(const RobotDescription& robot, const LmOptions& s);
/// The whole geometric calibration: registration of the nominal model, then LM on the geometric parameters
/// (regularised by the description's tolerances when it has them: geometric_settings).
FitResult calibrate_geometric(const RobotDescription& robot, const std::vector<Measurement>& m,
                              const LmOptions& s = {});
/// Method I: the geometric and non-geometric parameters, started from a geometric result.
FitResult calibrate_method1(const FitResult& geometric, const std::vector<Measurement>& m,
                            const LmOptions& s = {});

/// Standard deviations of the estimated parameters (`identified`) at `model`: the residual
/// variance s^2 = |r|^2 / (3m - p) times the diagonal of (B^T B)^-1, B the stacked Jacobian of
/// those parameters (computed column-scaled). Parameters not estimated get 0.
/// `covariance` (optional) gets the full n x n matrix (zero rows/columns for the others).
ParamVector parameter_std(const KinematicModel& model, const std::vector<Measurement>& m, const ParamMask& identified,
                          Eigen::MatrixXd* covariance = nullptr);
/// The same for a MAP fit with prior `prior_std` (> 0 entries) and noise `noise_m` per coordinate:
/// the posterior covariance (B^T B / noise^2 + diag(1 / prior_std^2))^-1 over the identified
/// parameters (prior-free ones get no prior term); defined for any number of poses.
ParamVector posterior_parameter_std(const KinematicModel& model, const std::vector<Measurement>& m, const ParamMask& identified,
                                    const ParamVector& prior_std, double noise_m, Eigen::MatrixXd* covariance = nullptr);

/// Joint-offset targets of Method II: the minimum-norm dq with model(q + dq) = measured,
/// solved by Gauss-Newton on the 3 equations (N unknowns) from dq = 0.
JointVector joint_correction_target(const KinematicModel& model, const Measurement& m, double* residual_m = nullptr);

}  // namespace pa10::calib
