#pragma once
/// @file identification.hpp
/// Geometric and Method I identification of any chain (the PA10: 37 and 68 parameters) by Levenberg-Marquardt with column scaling,
/// preceded by a rigid registration, with automatic identifiability analysis.
#include "pa10/compensator/names.hpp"
#include "pa10/calib/io_types.hpp"
#include "pa10/io/drift.hpp"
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
/// The same analysis over any stacked Jacobian B (its rows the design's equations, whitened) for
/// the candidate columns (indices into B's columns).
Identifiability identifiability_of_columns(const Eigen::MatrixXd& B, const std::vector<int>& candidates, double relative_threshold);

/// The loss of the measurement equations (docs/calibration.md, "Weights and robust loss"). Every
/// measurement's rows (3 for a position, 6 with an orientation) are whitened by their covariance;
/// e_i = |whitened residual| is compared with the scale s = median_i(e_i / m_d) (the MAD-type
/// scale: m_d the median of a chi distribution with d degrees of freedom, so s = 1 for Gaussian
/// rows of the assumed covariance); u_i = e_i / s. The loss is applied per measurement (a gross
/// error moves all its coordinates) by iteratively reweighted least squares:
///  - squared: w = 1;
///  - huber:   w = 1 for u <= k_d, k_d / u beyond (k_d = sqrt(chi2_d(0.95)): 2.80 for d = 3);
///  - cauchy:  w = 1 / (1 + (u / k_d)^2).
enum class Loss { kSquared, kHuber, kCauchy };
/// "squared" | "huber" | "cauchy"; throws pa10::Error naming the choices.
/// squared | huber | cauchy
const EnumNames<Loss>& loss_names();
Loss parse_loss(const std::string& name);
std::string to_string(Loss loss);

/// Where the noise level of the measurement equations comes from (`--prior`):
///  - description: the description's `unmodelled` (fixed), as the prior's counterweight;
///  - auto: from the data, the description's value only the first guess: the residual variance
///    of the unregularised fit of the parameters the measured postures identify (maximum
///    likelihood with N - p degrees of freedom), where N - p >= p; else the description's;
///  - off: no prior at all (the unregularised fit of the paper).
enum class NoisePrior { kAuto, kDescription, kOff };
/// auto | description | off
const EnumNames<NoisePrior>& noise_prior_names();
NoisePrior parse_noise_prior(const std::string& name);
std::string to_string(NoisePrior p);

using io::Tool;
using io::Drift;
using io::DriftVector;

/// Measurements moved to the reference time's tracker frame (io/drift.hpp: Drift::remove for the
/// positions, exp(-w) for the orientations); `m` as it is for an inactive drift. Every
/// measurement needs a time in the drift's column.
std::vector<Measurement> remove_drift(const Drift& d, const std::vector<Measurement>& m);

/// The tool a set of measurements needs (every reflector id beyond 0, an orientation if any row
/// has one), started at the chain's reflector offset (the other nests are estimated from there)
/// and, for the probe, at the chordal mean of R_flange(q)^T R_measured under `model`.
Tool tool_for(const KinematicModel& model, const std::vector<Measurement>& m);
/// Where the tool puts reflector `smr` in the tracker frame at q [m] (0: the chain's own).
Vector3d predicted_position(const KinematicModel& model, const Tool& tool, int smr, const JointVector& q);
/// The measurements a tool gives at each posture, for a design (observability, point selection):
/// per posture the chain's reflector (smr 0; with the probe's orientation when the tool has one),
/// then each further reflector. Their readings are the model's own (the Jacobian does not use them).
std::vector<Measurement> design_measurements(const KinematicModel& model, const Tool& tool, const std::vector<JointVector>& q);
/// The stacked Jacobian of measurements `m` (position rows 3, a probe's orientation 3 more) over
/// the chain's parameters then the tool's (Tool::parameter_names order), whitened relative to the
/// position noise: position rows in metres per unit, orientation rows times sigma_pos / sigma_rot.
Eigen::MatrixXd design_jacobian(const KinematicModel& model, const Tool& tool, const std::vector<Measurement>& m, double sigma_pos_m,
                                double sigma_rot_rad);
/// The probe's orientation R_tracker_probe at q.
Matrix3d predicted_orientation(const KinematicModel& model, const Tool& tool, const JointVector& q);
/// A measurement of reflector k > 0 moved to where the chain's reflector would have read it
/// (the rigid tool's difference predicted_position(0) - predicted_position(k) added): the rows the
/// position-only models (network, residual model, CV errors) take. Orientation is dropped.
Measurement as_primary(const KinematicModel& model, const Tool& tool, const Measurement& m);
std::vector<Measurement> as_primary(const KinematicModel& model, const Tool& tool, const std::vector<Measurement>& m);

/// What the estimation did with every measurement (FitResult::rows), in the input order.
struct RowFit {
  Vector3d residual_m = Vector3d::Zero();   ///< measured - predicted position (tracker frame)
  Vector3d rotation_residual_rad = Vector3d::Zero();  ///< Log(R_meas R_pred^T), tracker frame
  double standardized = 0;  ///< u = e / scale (see Loss)
  double weight = 1;        ///< the loss's weight (1: trusted as it is)
  bool gross = false;       ///< flagged a gross error (flag_gross_errors)
  int dof = 3;
};

/// A measurement is flagged a gross error when both hold:
///  - globally: its standardised residual is beyond sqrt(chi2_d(0.999)) (a clean row of the
///    assumed noise is there once in a thousand);
///  - locally: its residual is more than kGrossLocalRatio times the median residual of the
///    kGrossNeighbours nearest postures (joint space), itself excluded (for clean rows of one
///    noise level: beyond 4.6 sigma, once in 20 000). Real unmodelled errors
///    are smooth: where a whole region is off, its neighbours are too, and that is the model's
///    error, not the measurement's.
/// Rows with a non-finite standardised residual (left out of the fit) stay flagged. Sets
/// rows[i].gross.
inline constexpr int kGrossNeighbours = 8;
inline constexpr double kGrossLocalRatio = 3.0;
void flag_gross_errors(std::vector<RowFit>& rows, const std::vector<Measurement>& m);

/// The noise the estimation used, per kind of row.
struct NoiseEstimate {
  double position_m = 0;        ///< sigma per coordinate of a position row without a reported uncertainty
  double rotation_rad = 0;      ///< per axis of an orientation row (0: no orientation rows)
  double tracker_share = 0;     ///< share of the position variance the reported uncertainties carry (0..0.99)
  double rotation_share = 0;    ///< the same for urot
  double scale = 1;             ///< the robust scale s of the last round
  double effective_parameters = 0;  ///< gamma
  double prior_gamma = 0;       ///< the parameters the prior constrains that the data determine
  double prior_scale = 1;       ///< tau: the tolerances' scale the evidence chose (auto)
  /// The drift's prior: its rows, sum of their squared whitened values, the parameters it
  /// constrains that the data determine, and the scale of drift_prior_std the evidence chose.
  int drift_rows = 0;
  double drift_w2 = 0, drift_gamma = 0, drift_prior_scale = 1;
  double weighted_ssr_m2 = 0;   ///< sum of w_i e_i^2 sigma^2 (position-equivalent)
  double weighted_rows = 0;     ///< sum of w_i d_i
  int rounds = 0;               ///< reweighting rounds
  std::string source;           ///< where position_m came from (description, the data)
  double first_guess_m = 0;     ///< the description's value where it was the first guess
};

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
  /// The loss (see Loss). The library's default is squared; `calibrate` defaults to huber.
  Loss loss = Loss::kSquared;
  /// Estimate the noise from the data (NoisePrior::kAuto; prior_noise_m the first guess); false
  /// keeps prior_noise_m fixed.
  bool estimate_noise = false;
  /// Weight rows by the tracker's reported uncertainty where the measurements carry it (its
  /// share of the variance estimated from the data, never trusted in absolute terms).
  bool use_uncertainty = true;
  /// The centre of the prior (empty: the start parameters).
  ParamVector prior_centre;
  /// The tool to start from (empty: tool_for the measurements).
  Tool tool;
  int max_rounds = 30;  ///< reweighting rounds at most
  /// The registration's drift, estimated with the chain (io/drift.hpp): its kind, time column,
  /// session starts or knots and whether a scale; values of the right count the start (else 0).
  /// Kind none: one rigid registration (the centre: the measurements' centroid where 0).
  Drift drift;
  /// The drift's prior, 1 sigma of [d (m), w (rad), s]: of each session's offset from the
  /// reference session; of the spline's change over the whole campaign (a random walk between
  /// knots): the physical bound of a laser tracker's drift over a campaign. The evidence
  /// (MacKay's fixed point) tightens it where the data do not ask for a drift, never widens it.
  DriftVector drift_prior_std = (DriftVector() << 1e-3, 1e-3, 1e-3, 0.5e-3, 0.5e-3, 0.5e-3, 2e-5).finished();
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
  Tool tool;                     ///< the tool's estimated parameters (empty for one reflector)
  Drift drift;                   ///< the drift's estimate (kind none: a rigid registration)
  std::string loss = "squared";  ///< to_string(LmOptions::loss)
  std::vector<RowFit> rows;      ///< per measurement: residual, weight, flag
  NoiseEstimate noise;
  /// Covariance of the chain's parameters from the whitened, weighted equations (and the prior
  /// where there is one): n x n, zero for the parameters not estimated.
  Eigen::MatrixXd covariance;
  ParamVector parameter_std;     ///< sqrt of its diagonal
  /// Measurements the loss down-weighted (weight < 1) and those flagged gross errors.
  int downweighted() const;
  int gross() const;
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
