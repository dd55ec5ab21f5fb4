#pragma once
/// @file robustness.hpp
/// The gross-error study (`pa10cal robustness`): move a seeded fraction of the measurements by a
/// few millimetres in random directions, then calibrate with the robust loss and with plain least
/// squares, on the clean and on the corrupted data. Every left-out pose is compared with its
/// clean reading (what the corrupted calibration predicts against what the arm did), and the
/// outlier report of the corrupted calibration is checked against the poses that were moved.
#include "pa10/calib/pipeline.hpp"

#include <string>
#include <vector>

namespace pa10::experiments {

struct RobustnessOptions {
  double fraction = 0.05;              ///< of the measurements moved
  double min_mm = 2, max_mm = 20;      ///< the displacement, uniform in [min, max]
  unsigned seed = 1;                   ///< which poses, how far, which direction
  calib::CalibrateOptions calibrate;   ///< its loss is the robust one compared with squared
  std::vector<std::string> methods;    ///< the CV candidates (empty: all)
};

struct RobustnessRow {
  std::string loss, data;              ///< "huber" / "squared", "clean" / "corrupted"
  calib::CrossValidation cv;           ///< against the clean readings
  std::string shipped;                 ///< what auto would ship
  double shipped_mean_mm = 0;
};

struct RobustnessResult {
  std::vector<int> moved;              ///< indices of the moved measurements
  std::vector<RobustnessRow> rows;
  /// The outlier report of the corrupted calibration (robust loss, the shipped method).
  std::string report_model;
  int moved_named = 0, others_flagged = 0, others = 0, clean_flagged = 0;
  int downweighted = 0;
};

RobustnessResult run_robustness(const RobotDescription& robot, const std::vector<io::Measurement>& clean, const RobustnessOptions& o,
                                const std::function<void(const std::string&)>& progress = {});
std::string format_robustness(const RobustnessResult& r, const RobustnessOptions& o);

}  // namespace pa10::experiments
