#pragma once
// The paper's experiment on the digital twin (Section IV, Table II, Fig. 10).
#include "pa10/calib/pipeline.hpp"
#include "pa10/vcan/twin.hpp"

#include <string>
#include <vector>

namespace pa10::tools {

struct ExperimentOptions {
  std::string twin_path;
  unsigned seed = 1;                       ///< measurement noise and network seed
  std::string network_input = "position";  ///< the paper's network input
  bool quiet = false;
};

struct TrialErrors {
  std::string method;
  int trial = 0;
  std::vector<double> errors_m;  ///< along the circle
  double mean_m = 0, max_m = 0;
  int refused = 0;               ///< targets the compensator refused
};

struct ExperimentResult {
  std::vector<TrialErrors> trials;  ///< method-major: nominal, geometric, method1, nn; trials 1-3
  std::vector<calib::Calibration> calibrations;
  std::vector<std::string> unidentifiable_geometric;
  int effective_rank_geometric = 0;
  double geometric_seconds = 0, network_seconds = 0;
  const TrialErrors& at(const std::string& method, int trial) const;
};

ExperimentResult run_experiment(const ExperimentOptions& o);
/// The Table II equivalent as text.
std::string format_table(const ExperimentResult& r);
/// Fig. 10 (error along the circle, Trial 1) as CSV + gnuplot PNG in `dir`; returns the PNG path
/// ("" if gnuplot is missing; the CSV is always written).
std::string write_fig10(const ExperimentResult& r, const std::string& dir);

}  // namespace pa10::tools
