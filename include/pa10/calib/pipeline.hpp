#pragma once
/// @file pipeline.hpp
/// The calibration chain as used by the CLI: calibrate by method, predict, correct.
#include "pa10/calib/calibration_file.hpp"
#include "pa10/calib/identification.hpp"

#include <functional>
#include <string>
#include <vector>

namespace pa10::calib {

struct CalibrateOptions {
  std::string method = "geometric";       ///< geometric | method1 | nn
  std::string network_input = "position"; ///< nn only: position (the paper's) | joints
  unsigned seed = 1;
  TrainSettings train;
  LmSettings lm;
  std::function<void(const std::string&)> progress;  ///< optional progress lines
};

/// Registration + geometric LM (+ Method I, or + Method II network).
Calibration calibrate(const RobotDescription& robot, const std::vector<Measurement>& m,
                      const CalibrateOptions& o);
/// The registered nominal model as a calibration (method "nominal"), for comparisons.
Calibration nominal_calibration(const RobotDescription& robot, const std::vector<Measurement>& m);

/// Positions the calibration expects for commands q (model + network compensation) [m].
Vector3d predict(const CompensatorParams& p, const Vector7d& q);

struct Correction {
  Vector7d q_rad;
  CorrectionStatus status;
};
/// Joint commands for targets (tracker frame, m) through the compensator (the loop's code path),
/// each target independent (cold start, no step limit).
std::vector<Correction> correct_targets(const CompensatorParams& p, const std::vector<Vector3d>& targets);

}  // namespace pa10::calib
