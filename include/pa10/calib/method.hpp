#pragma once
/// @file method.hpp
/// Calibration methods as objects behind one interface. Every method starts from the same
/// geometric stage (registration, geometric LM with the description's prior, covariance), which
/// `calibrate` runs; a method then adds what it models (calib/src/methods/, one file each):
///  - geometric: nothing (the stage itself);
///  - method1: the chain's non-geometric parameters (transmission sinusoids per joint, gravity
///    compliance of the joints the description lists), one LM over the whole layout;
///  - nn: Method II's network, tip position (or joints) -> N joint corrections;
///  - residual: a Gaussian process of what the geometric model leaves, in the robot's joint space;
///  - method1_residual: Method I (with the joints' wobble), then that GP of what it leaves;
///  - residual_time: the residual GP with the acquisition time as one more input (offline).
/// A new method is one new file (a CalibrationMethod and a function returning it) and its line
/// in the registry (calib/src/methods/registry.cpp): `calibrate --method`, `auto`'s
/// cross-validation, the report's labels and the CLI's choices all read the registry. What a
/// method stores goes in the calibration file's sections (io/calibration_file.hpp), which the
/// compensator reads by content, never by the method's name.
#include "pa10/calib/identification.hpp"
#include "pa10/calib/io_types.hpp"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace pa10::calib {

struct CalibrateOptions;

/// What a method gets from the geometric stage.
struct MethodContext {
  const RobotDescription& robot;
  const std::vector<Measurement>& measurements;  ///< as they came (every kind of row)
  /// The same as reflector positions of the chain's own reflector (as_primary under the geometric
  /// stage's tool): what the position-only models (network, residual model) learn from.
  const std::vector<Measurement>& primary;
  const CalibrateOptions& options;
  const FitResult& geometric;                     ///< the geometric stage's fit
  /// What the shipped model's loss did with every measurement (starts as the geometric stage's;
  /// a method that weights the measurements itself replaces it) and whose residuals they are.
  std::vector<RowFit>& rows;
  std::string& rows_model;
  const std::function<void(const std::string&)>& say;  ///< progress lines (verbose runs)
  /// The calibrations other methods already made from the same geometric stage and data, by
  /// name (the cross-validation's fold; null elsewhere): a method that extends another may take
  /// its result instead of fitting it again (the same inputs give the same result). Only the
  /// calibration: `rows` then stays the stage's (the cross-validation does not read it).
  const std::map<std::string, Calibration>* done = nullptr;
};

class CalibrationMethod {
 public:
  virtual ~CalibrationMethod() = default;
  /// The name in files and on the command line ("method1").
  virtual std::string name() const = 0;
  /// For tables and the report ("Method I (+ transmission, compliance)").
  virtual std::string label() const = 0;
  /// It estimates the chain's non-geometric parameters too (the report's parameter table shows
  /// the whole layout, not only the geometric part).
  virtual bool estimates_non_geometric() const { return false; }
  /// It needs the measurements' acquisition time (pose_id or t_s): no candidate of `auto` where
  /// they carry none or `--drift off` says not to use it.
  virtual bool needs_time() const { return false; }
  /// Add the method's model to `c`, which holds the geometric stage's result (parameters, their
  /// σ and covariance, the identified set, fit.geometric). Throws pa10::Error on bad options.
  virtual void fit(const MethodContext& ctx, Calibration& c) const = 0;
};

/// Every method, in the order `auto` compares them (geometric first).
const std::vector<const CalibrationMethod*>& calibration_method_registry();
/// The method called `name`; throws pa10::Error naming the known ones.
const CalibrationMethod& calibration_method(const std::string& name);
/// The registry's names, in its order.
const std::vector<std::string>& calibration_methods();
/// A method's label ("nominal (registered)" for the registered nominal model; an unknown name as it is).
std::string method_label(const std::string& name);

}  // namespace pa10::calib
