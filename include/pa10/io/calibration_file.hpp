#pragma once
/// @file calibration_file.hpp
/// The calibration file (JSON, schema "pa10cal.calibration" version 1; docs/calibration-file.md)
/// and its conversions: to the compensator's parameters, and to a C++ header for builds that
/// compile the weights in.
#include "pa10/io/csv.hpp"
#include "pa10/io/drift.hpp"
#include "pa10/io/model_data.hpp"
#include "pa10/compensator/compensator.hpp"
#include "pa10/compensator/robot.hpp"

#include <nlohmann/json_fwd.hpp>  // the full header where to_json / from_json are called

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pa10::io {

inline constexpr int kCalibrationSchemaVersion = 1;

/// The statistics of one identification (geometric or Method I), as the file's "fit" keeps them.
struct FitSummary {
  int iterations = 0;
  std::string termination;
  double seconds = 0;
  double rms_before_mm = 0, mean_before_mm = 0, rms_after_mm = 0, mean_after_mm = 0, max_after_mm = 0;
  int candidates = 0, effective_rank = 0;
  double relative_threshold = 0;
  std::vector<std::string> unidentifiable;  ///< parameter names fixed at nominal
  std::vector<double> singular_values_scaled;
  /// How the rows were weighted (docs/calibration.md, "Weights and robust loss").
  std::string loss = "squared";
  std::string noise_source;      ///< "description", "data (type-II ML)", "data (residual RMS)"
  double noise_mm = 0;           ///< sigma per coordinate of a position row
  double noise_mrad = 0;         ///< per axis of an orientation row (0: none)
  double tracker_share = 0;      ///< share of the variance the reported uncertainties carry
  double robust_scale = 1;       ///< the loss's scale (MAD type) in units of the noise
  int downweighted = 0, gross = 0;  ///< measurements the loss down-weighted / flagged gross errors
};
/// The network training of Method II.
struct NetworkSummary {
  std::string input;
  std::string loss = "joint";  ///< "tip" (position space) or "joint" (standardised dq)
  /// "none" (trained on the measurements) or "residual" (taught by the residual GP: the measured
  /// poses and `teacher_samples` near each, their joints spread by `teacher_sigma_rad`)
  std::string teacher = "none";
  int teacher_samples = 0;
  double teacher_sigma_rad = 0;
  int epochs = 0, best_epoch = 0, n_train = 0, n_validation = 0;
  int excluded = 0;  ///< measurements left out as gross errors
  double train_rmse_rad = 0, validation_rmse_rad = 0;          ///< joint loss
  double train_rmse_tip_mm = 0, validation_rmse_tip_mm = 0;    ///< tip loss, per axis
  double weight_decay = 0;
  std::vector<int> dropped_inputs;  ///< inputs that did not vary (0-based)
  bool refit_on_all = false;
  double seconds = 0, target_solve_worst_residual_m = 0;
  unsigned seed = 0;
};
/// The residual model's fit.
struct ResidualSummary {
  std::string base;  ///< the kinematic model underneath ("geometric")
  int support = 0, excluded = 0, iterations = 0, inputs = 0;
  double signal_std_mm = 0, noise_std_mm = 0, log_marginal_likelihood = 0, seconds = 0;
  double train_mean_mm = 0;  ///< on the fitted measurements (optimistic; the CV table is not)
};
/// The geometric fit's residuals as a smooth field (calib::fit_unmodelled_field on all the
/// measurements): what select-points --floor-from takes for the accuracy criterion.
struct UnmodelledFieldSummary {
  double rms_per_axis_mm = 0;
  double length_mm = 0;  ///< 0: no correlation found
  double nugget = 1;
  std::size_t pairs = 0;
};
/// One method's row of the cross-validation table (errors of the left-out poses, mm).
struct CvRow {
  std::string method;
  double mean_mm = 0, median_mm = 0, p95_mm = 0, max_mm = 0;
  double se_mm = 0;              ///< standard error of the mean
  double paired_diff_mm = 0;     ///< mean(error - geometric's error) on the same poses
  double paired_se_mm = 0;       ///< its standard error
  double seconds = 0;            ///< all folds
  std::string error;             ///< non-empty: the method could not be fitted on some fold
};
struct CrossValidation {
  int folds = 0, poses = 0;
  unsigned seed = 0;
  std::string fold_kind = "random";  ///< random | blocked (calib::CvFolds: runs of the acquisition order, re-registered)
  double wall_seconds = 0;           ///< the whole cross-validation, wall clock
  int threads = 1;                   ///< folds run at once
  double peak_memory_mib = 0;        ///< the process's peak resident memory when it ended
  std::vector<CvRow> rows;
  std::string shipped;  ///< the method the file carries
  std::string reason;   ///< why
};
/// A calibration moved to another tracker station (calib/station.hpp, `pa10cal restation`): how
/// the station was fitted and how well its poses pin it.
struct StationSummary {
  std::string registration;        ///< rigid | rigid+tool
  std::string measurements;        ///< the file it was fitted on
  int poses = 0;
  double rms_mm = 0;               ///< RMS per axis of the fitted poses' residuals
  double chi2_dof = 0;             ///< their reduced chi-square against the expected sigma
  double sigma_mean_mm = 0, sigma_max_mm = 0;  ///< the station's 1 sigma per axis over the data poses
  double rotation_sigma_mrad = 0;  ///< the station rotation's largest 1 sigma
  std::vector<double> reflector_shift_mm;  ///< rigid+tool: the reflector's shift (flange frame)
};
/// What a calibration reports about its fits: typed here, JSON only in the file.
struct FitReport {
  std::optional<FitSummary> geometric, method1;
  std::optional<NetworkSummary> network;
  std::optional<ResidualSummary> residual;
  std::optional<CrossValidation> cross_validation;
  /// Where `cross_validation` is the blocked folds' (the data carry time): the random folds'
  /// table, shown beside it (it does not decide).
  std::optional<CrossValidation> cross_validation_random;
  /// How the drift model was chosen (`--drift auto`): the geometric model's CV with each drift
  /// candidate as a row ("none", "sessions", "spline:4"), shipped the chosen one.
  std::optional<CrossValidation> drift_selection;
  /// How the joints' wobble orders were chosen (`--wobble auto`): Method I's CV, a row per
  /// candidate ("none", "S:2", ...), shipped the chosen orders ("S:4,L:2").
  std::optional<CrossValidation> wobble_selection;
  std::optional<UnmodelledFieldSummary> unmodelled_field;  ///< of the geometric fit's residuals
  std::optional<double> mean_after_mm;  ///< the registered nominal model (method "nominal")
  std::optional<StationSummary> station;  ///< set where the calibration was moved to a new station
  /// The last identification: Method I's when there is one, else the geometric one.
  const FitSummary* last() const { return method1 ? &*method1 : geometric ? &*geometric : nullptr; }
};

/// The tool beyond the chain's own reflector (reflector_in_flange, `smr` 0): further reflectors'
/// offsets on the flange (flange frame, m) and a 6-DoF probe's orientation on the flange. A fit
/// estimates them beside the chain's parameters when the measurements carry them.
struct Tool {
  std::vector<int> smr;               ///< reflector ids >= 1, ascending
  std::vector<Vector3d> offset_m;     ///< one per id, in the flange frame
  std::vector<Vector3d> offset_std_m; ///< their 1 sigma (0: not estimated)
  bool probe = false;                 ///< the measurements carry the probe's orientation
  Eigen::Matrix3d R_flange_probe = Eigen::Matrix3d::Identity();
  Vector3d probe_std_rad = Vector3d::Zero();  ///< 1 sigma of its rotation (flange axes)
  int size() const { return 3 * static_cast<int>(smr.size()) + (probe ? 3 : 0); }
  bool empty() const { return size() == 0; }
  /// Index into smr/offset_m of reflector `id` (>= 1); -1 if the tool has none of that id.
  int index_of(int id) const;
  /// Names of the tool's parameters in the fit's order: smr1_x, smr1_y, smr1_z, ..., probe_rx/ry/rz.
  std::vector<std::string> parameter_names() const;
};

struct Calibration {
  RobotDescription robot;
  std::string method;             ///< "nominal" (registered), "geometric", "method1", "nn" or
                                  ///< "residual" (geometric + residual model)
  ParamVector parameters;         ///< the calibrated vector (the robot's chain, parameters.hpp)
  ParamMask identified;           ///< which were estimated
  ParamVector parameter_std;      ///< 1-sigma of the estimated ones (0: fixed)
  /// Their covariance (n x n, zero for the fixed ones; empty in older files).
  Eigen::MatrixXd parameter_covariance;
  ParamVector nominal_registered; ///< nominal model with the registered base (joint-target mode)
  std::optional<NetworkWeights> network;
  /// The calibrated and the registered nominal model (the robot's chain with those parameters).
  KinematicModel model() const { return KinematicModel(robot.structure(), parameters); }
  KinematicModel nominal_model() const { return KinematicModel(robot.structure(), nominal_registered); }
  std::optional<ResidualModel> residual;     ///< method "residual"
  std::optional<ResidualModel> data_region;  ///< the calibration poses (coverage), other methods
  /// Method "residual_time": the residual model over the joints and time, for predictions at a
  /// time (offline; the loop uses `residual`, the joint-space model of the same residuals).
  std::optional<ResidualModel> temporal_residual;
  FitReport fit;                  ///< fit statistics ("fit" in the file)
  Tool tool;                      ///< further reflectors and the probe ("tool"; absent: none)
  /// The campaign's tool file (`calibrate --tool`; "tool_nominal"): the nests' and the probe's
  /// nominal places on the flange, which a TCP rigid with them is moved from (the program
  /// filter). Absent: not given.
  std::optional<Tool> nominal_tool;
  /// The registration's drift over the campaign ("drift"; absent: rigid). `parameters` hold the
  /// registration at drift.reference_time; predictions for a time add drift.at(t).
  Drift drift;
};

/// The calibration of `method` among `cals`; throws pa10::Error naming it when there is none.
const Calibration& find_method(const std::vector<Calibration>& cals, const std::string& method);

nlohmann::json to_json(const Calibration& c);
/// Validates schema, version, shapes and finiteness; errors name `origin` and the JSON path.
Calibration from_json(const nlohmann::json& j, const std::string& origin);

void save_calibration(const std::string& path, const Calibration& c);
Calibration load_calibration(const std::string& path);

/// Compensator parameters for a calibration; throws pa10::Error if they do not validate.
CompensatorParams make_compensator_params(const Calibration& c, const CompensatorOptions& s = {});

/// A C++ header with the parameters and network as constexpr arrays (namespace pa10::compiled).
std::string export_header(const Calibration& c);

}  // namespace pa10::io
