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

namespace pa10::tools {

struct SelectionExperimentOptions {
  std::string twin_path;
  unsigned seed = 1;
  int generations = 1000;
  int random_sets = 10;
  std::vector<int> ks{8, 12, 15};
  bool quiet = false;
};

struct SelectionRow {
  int k = 0;
  std::string stage;  ///< "random", "ga gen N", "exchange", "es", "grid"
  double oi = 0;
  double error_mean_m = -1;  ///< Trial 1 verification, geometric calibration on these points; < 0 failed
  std::string note;
};

struct SelectionExperimentResult {
  std::vector<SelectionRow> rows;
  std::vector<Vector3d> ga8_points_base;  ///< the GA's final 8 points (Fig. 13)
  double ga_seconds_k8 = 0;
  std::vector<std::pair<std::size_t, double>> ga_curve_k8, exchange_curve_k8, es_curve_k8;  ///< evaluations -> best O1
  const SelectionRow& find(int k, const std::string& stage) const;
  double mean_random_oi(int k) const;
};

SelectionExperimentResult run_selection_experiment(const SelectionExperimentOptions& o);
std::string format_selection_table(const SelectionExperimentResult& r);
/// Fig. 12 (OI vs error) and Fig. 13 (GA points in 3-D) into `dir`; returns the PNG paths.
std::vector<std::string> write_fig12_13(const SelectionExperimentResult& r, const std::string& dir);

}  // namespace pa10::tools
