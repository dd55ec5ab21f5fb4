#pragma once
/// @file calibration_file.hpp
/// The calibration file (JSON, schema "pa10cal.calibration" version 1; docs/calibration-file.md)
/// and its conversions: to the compensator's parameters, and to a C++ header for builds that
/// compile the weights in.
#include "pa10/calib/network.hpp"
#include "pa10/compensator/compensator.hpp"
#include "pa10/compensator/robot.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace pa10::calib {

inline constexpr int kCalibrationSchemaVersion = 1;

struct Calibration {
  RobotDescription robot;
  std::string method;             ///< "nominal" (registered), "geometric", "method1" or "nn"
  ParamVector parameters;         ///< the calibrated 68-vector
  ParamMask identified;           ///< which were estimated
  ParamVector nominal_registered; ///< nominal model with the registered base (joint-target mode)
  std::optional<NetworkWeights> network;
  nlohmann::json fit = nlohmann::json::object();  ///< fit statistics, free-form
};

nlohmann::json to_json(const Calibration& c);
/// Validates schema, version, shapes and finiteness; errors name `origin` and the JSON path.
Calibration from_json(const nlohmann::json& j, const std::string& origin);

void save_calibration(const std::string& path, const Calibration& c);
Calibration load_calibration(const std::string& path);

/// Compensator parameters for a calibration; throws pa10::Error if they do not validate.
CompensatorParams make_compensator_params(const Calibration& c, const CompensatorSettings& s = {});

/// A C++ header with the parameters and network as constexpr arrays (namespace pa10::compiled).
std::string export_header(const Calibration& c);

}  // namespace pa10::calib
