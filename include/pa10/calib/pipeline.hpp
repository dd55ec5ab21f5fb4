#pragma once
/// @file pipeline.hpp
/// The calibration chain as used by the CLI: calibrate by method, predict, correct.
#include "pa10/calib/io_types.hpp"
#include "pa10/calib/identification.hpp"
#include "pa10/calib/drift.hpp"
#include "pa10/calib/method.hpp"
#include "pa10/calib/network.hpp"
#include "pa10/calib/residual.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace pa10::calib {


/// The Method II network's training loss: tip (position-space, through the model's Jacobian) |
/// joint (the standardised joint corrections, the original formulation).
enum class NetworkLoss { kTip, kJoint };
const EnumNames<NetworkLoss>& network_loss_names();
std::string to_string(NetworkLoss l);

/// Where the Method II network's samples come from: none (the measured poses, each labelled by
/// its own measurement: the paper's) | residual (the residual model's GP, fitted on the same
/// measurements, teaches: every measured pose labelled by the GP's posterior mean, and
/// `network_teacher_samples` poses more near each, each driven revolute joint moved by a normal
/// of `network_teacher_sigma_rad` within its limits, labelled the same way).
enum class NetworkTeacher { kNone, kResidual };
const EnumNames<NetworkTeacher>& network_teacher_names();
std::string to_string(NetworkTeacher t);

/// How cross-validation deals the poses into folds:
///  - random: a seeded shuffle (every fold a sample of the whole campaign);
///  - blocked: fold f is the f-th of k contiguous runs of the acquisition order (the
///    measurements' time column), and each run is evaluated as the next campaign would be: its
///    poses predicted at no time (the arm's own error, without the campaign's drift), read in a
///    tracker frame of their own (each pose by a station fitted on the run's other poses,
///    calib::validate). Poses near in time share the campaign's drift; random folds let a model
///    that follows the drift interpolate it from a pose's neighbours, which no next campaign
///    allows.
///  - auto (`--method auto` only): where the measurements carry time, both, the model shipped
///    by the blocked folds; else random. cross_validate takes it as random.
enum class CvFolds { kAuto, kRandom, kBlocked };
/// auto | random | blocked
const EnumNames<CvFolds>& cv_fold_names();

struct CalibrateOptions {
  std::string method = "geometric";       ///< a registered method (calibration_methods()) or auto
  /// The campaign's tool file (its nests' and probe's nominal places): the nests' first guess
  /// in the fit (else the chain's reflector offset), kept in the calibration (nominal_tool).
  std::optional<Tool> nominal_tool;
  NetworkInput network_input = NetworkInput::kPosition;  ///< nn only: position (the paper's) | joints
  NetworkLoss network_loss = NetworkLoss::kTip;          ///< nn only
  NetworkTeacher network_teacher = NetworkTeacher::kNone;  ///< nn only
  int network_teacher_samples = 10;                      ///< nn, teacher residual: poses added per measured one
  double network_teacher_sigma_rad = 0.2;                ///< nn, teacher residual: their joints' spread [rad]
  unsigned seed = 1;
  TrainOptions train;
  LmOptions lm;
  ResidualOptions residual;
  int cv_folds = 5;                        ///< auto: k of the k-fold cross-validation
  unsigned cv_seed = 1;                    ///< auto: the fold assignment
  CvFolds cv_fold_kind = CvFolds::kAuto;   ///< the folds (auto: both where there is time, shipped by blocked)
  /// Folds cross-validated at once (0: one per core). The outcome does not depend on it.
  int threads = 0;
  std::vector<std::string> cv_methods;     ///< auto: the candidates (empty: all)
  bool verbose = false;                    ///< progress lines through pa10::log (source "calibrate")
  /// The loss of every method's fit (identification.hpp, Loss): squared | huber | cauchy.
  Loss loss = Loss::kHuber;
  /// Where the noise level comes from (NoisePrior): auto (the default: from the data, the
  /// description's `unmodelled` the first guess) | description (fixed) | off (no prior: the
  /// plain fit).
  NoisePrior prior = NoisePrior::kAuto;
  /// The campaign's drift (drift.hpp, docs/calibration.md "Drift"; parse_drift_choice reads the text):
  ///  - none (the default): one rigid registration; the time, where the measurements carry
  ///    pose_id or t_s, is still an input of the methods that take one (residual_time);
  ///  - off: no time used at all (the model for new poses);
  ///  - sessions: one registration per session (the file's session column, else change points);
  ///  - spline | spline:K: a smooth registration over time, K intervals (spline alone: 4);
  ///  - auto: none, sessions and spline:2/4/8 compared by the geometric model's
  ///    cross-validation, the best that beats none by more than its paired standard error.
  /// The default is none because on real data (the shared right arm) the temporal residual
  /// model on a rigid registration predicts best, and a drift chosen by the geometric model's CV
  /// takes some of the arm's own error into the registration (docs/calibration.md has the table).
  DriftChoice drift{DriftChoice::Kind::kNone, 0};
  bool drift_scale = true;               ///< estimate the tracker's scale with the drift
  ChangePointOptions change_points;      ///< sessions: the detection's settings
  /// The joints' axis wobble (parameters.hpp; fitted by the methods that estimate the
  /// non-geometric terms, method1 and method1_residual):
  ///  - description (the default): the orders the robot description gives (`wobble:` per joint);
  ///  - off: none;
  ///  - a list "S:4,L:2" or "2:4,3:2": those joints' orders (by name or 1-based number), the
  ///    others none;
  ///  - auto: chosen by Method I's cross-validation, joint by joint from the base to the tip,
  ///    orders 1, 2 and 4, each kept only where it beats the orders before it by more than the
  ///    paired standard error (the table in fit.wobble_selection).
  std::string wobble = "description";
};

/// The robot with the wobble orders `spec` gives (description, off or a list; not auto).
/// Throws pa10::Error naming the bad entry.
RobotDescription with_wobble(const RobotDescription& robot, const std::string& spec);
/// "S:4,L:2" for the robot's wobble orders ("off" for none).
std::string wobble_spec(const RobotDescription& robot);
/// The robot with the wobble `o.wobble` resolves to for measurements `m` (auto: Method I's
/// cross-validation, its table in `selection`, optional).
RobotDescription resolve_wobble(const RobotDescription& robot, const std::vector<Measurement>& m, const CalibrateOptions& o,
                                CrossValidation* selection = nullptr);

/// The drift `o.drift` resolves to for measurements `m`: off where they carry no time; auto
/// decided by the geometric model's cross-validation (its table in `selection`, optional).
DriftChoice resolve_drift(const RobotDescription& robot, const std::vector<Measurement>& m, const CalibrateOptions& o,
                          CrossValidation* selection = nullptr);
/// The geometric stage with the drift `choice` (not auto): the rigid fit, then the sessions or the
/// spline fitted with the robot where the choice asks for them.
FitResult geometric_stage(const RobotDescription& robot, const std::vector<Measurement>& m, const LmOptions& gs, const DriftChoice& choice,
                          const CalibrateOptions& o, const std::function<void(const std::string&)>& say);

/// `o.lm` with the loss and the noise prior of `o` applied (what every method's fit uses).
LmOptions fit_settings(const CalibrateOptions& o);

/// Registration + geometric LM (+ Method I, + Method II network, or + the residual model).
/// Method "auto": cross_validate() the candidates, ship the best only if it beats geometric by
/// more than the paired standard error (else geometric), refit it on all poses; the table and
/// the reason are in fit.cross_validation.
/// `rows` (optional) gets what the shipped model's loss did with every measurement (outliers.hpp),
/// `rows_model` whose residuals they are.
Calibration calibrate(const RobotDescription& robot, const std::vector<Measurement>& m,
                      const CalibrateOptions& o, std::vector<RowFit>* rows = nullptr, std::string* rows_model = nullptr);
/// The registered nominal model as a calibration (method "nominal"), for comparisons.
Calibration nominal_calibration(const RobotDescription& robot, const std::vector<Measurement>& m);

/// Each measurement's fold (0..k-1) under o.cv_fold_kind and o.cv_seed (throws for blocked
/// folds without a time column).
std::vector<int> fold_assignment(const std::vector<Measurement>& m, int k, const CalibrateOptions& o);

/// k-fold cross-validation of the whole pipeline for each method: folds by fold_assignment;
/// each fold calibrates on the others (registration included) and predicts its own poses.
/// `errors` (optional) gets every method's left-out errors [m], in pose order.
/// `truth` (optional, one per measurement): what the left-out poses are compared with instead of
/// the measurements themselves (a study that corrupted `m` compares with the clean readings).
CrossValidation cross_validate(const RobotDescription& robot, const std::vector<Measurement>& m,
                               const CalibrateOptions& o, const std::vector<std::string>& methods,
                               std::vector<std::vector<double>>* errors = nullptr,
                               const std::vector<Measurement>* truth = nullptr);

/// The rule of `auto`: sets cv.shipped and cv.reason (the lowest mean among the methods that beat
/// geometric by more than their paired standard error; else geometric).
void decide_shipped(CrossValidation& cv);

/// Positions the calibration expects for commands q (model + residual model or network
/// compensation) [m], at the drift's reference time (pa10::io::Drift::apply moves them to a time); `distance` (optional) gets the distance of q to the calibration data
/// [length scales, ResidualField], 0 when the calibration carries no data region.
Vector3d predict(const CompensatorParams& p, const JointVector& q, double* distance = nullptr);

/// Where the calibration expects the reading of a measurement row (its q, and its time where it
/// has one): predict() at the reference time, plus the drift to the row's time (io/drift.hpp), and
/// with the temporal residual model (method residual_time) in place of the joint-space one.
Vector3d predict_at(const Calibration& c, const CompensatorParams& p, const Measurement& x);

struct Correction {
  JointVector q_rad;
  CorrectionStatus status;
  Coverage coverage = Coverage::kUnknown;  ///< of the corrected posture (calibration data region)
  double distance = 0;                     ///< to the nearest calibration pose [length scales]
};
/// Joint commands for targets (tracker frame, m) through the compensator (the loop's code path),
/// each target independent (cold start, no step limit). Without `seeds`, each IK starts from
/// the reference posture and keeps its family (the loop's cold start). With seeds (rows of
/// joints, e.g. data_postures()), each target's IK starts from, and is pulled toward, the seed
/// whose calibrated position is nearest to it: the posture family the calibration's data were
/// taken in there, where the calibration predicts best.
std::vector<Correction> correct_targets(const CompensatorParams& p, const std::vector<Vector3d>& targets,
                                        const Eigen::MatrixXd& seeds = {});
/// The postures the calibration was fitted on (rows of joints [rad]): the residual model's or the
/// data region's poses; empty for a file that keeps none.
Eigen::MatrixXd data_postures(const Calibration& c);

}  // namespace pa10::calib
