#pragma once
// The paper's experiment on the digital twin (Section IV, Table II, Fig. 10).
#include "pa10/calib/identification.hpp"
#include "pa10/calib/pipeline.hpp"
#include "pa10/calib/point_selection.hpp"
#include "pa10/vcan/twin.hpp"

#include <optional>
#include <string>
#include <vector>

namespace pa10::experiments {

struct ExperimentOptions {
  std::string twin_path;
  unsigned seed = 1;                       ///< measurement noise and network seed
  unsigned twin_seed = 0;                  ///< > 0: replaces the twin file's seed (other error draws)
  NetworkInput network_input = NetworkInput::kPosition;  ///< the paper's network input
  bool quiet = false;
  /// Methods calibrated beside the registered nominal model ("auto": the one it ships).
  std::vector<std::string> methods{"geometric", "method1", "nn", "residual", "auto"};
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
  std::vector<io::Calibration> calibrations;
  /// The row label of each calibration (its method, or "auto" for the one --method auto chose);
  /// empty: the methods.
  std::vector<std::string> labels;
  std::vector<std::string> unidentifiable_geometric;
  int effective_rank_geometric = 0;
  int geometric_candidates = 0;  ///< the chain's geometric parameters (the PA10: 37)
  double geometric_seconds = 0, network_seconds = 0;
  const TrialErrors& at(const std::string& method, int trial) const;
};

ExperimentResult run_experiment(const ExperimentOptions& o);
/// The summary fields of `r` from its calibrations: the geometric fit's rank, candidates,
/// unidentifiable parameters and time, the network's training time.
void summarise_fits(ExperimentResult& r);
/// The Table II equivalent as text.
std::string format_table(const ExperimentResult& r);
/// A method's name for tables and plots ("geometric" -> "geometric (37 parameters)").
std::string method_name(const std::string& method);
/// Fig. 10 (error along the circle, Trial 1, every method measured) as CSV + gnuplot PNG in `dir`; returns the PNG path
/// ("" if gnuplot is missing; the CSV is always written).
std::string write_fig10(const ExperimentResult& r, const std::string& dir);

}  // namespace pa10::experiments

namespace pa10::experiments {

struct SelectionExperimentOptions {
  std::string twin_path;
  /// The twin's errors on this arm instead of the twin file's robot (`demo --robot`).
  std::optional<RobotDescription> robot;
  unsigned seed = 1;
  int generations = 1000;
  int random_sets = 10;
  std::vector<int> ks{8, 12, 15};
  int seed_runs = 10;  ///< k = 8: GA runs from this many seeds, and as many more random sets, for the summary
  bool accuracy = true;  ///< k = 8 also by the accuracy criterion with the twin's prior (issue 15)
  bool quiet = false;
};

/// Mean, min and max over runs (errors in m; failed calibrations are counted, not averaged).
struct RunSummary {
  int runs = 0, failed = 0;
  double oi_mean = 0, error_mean_m = 0, error_median_m = 0, error_min_m = 0, error_max_m = 0;
};

/// k = 8 on the twin by the accuracy criterion (issue 15). The prior is the twin's own error
/// distribution (its geometric sigmas as tolerances), the noise the geometric residual per axis of
/// the 7 x 7 x 6 grid calibration; candidates are that grid's postures, the work poses the Trial 1
/// circle's. Every set (chosen, random, the grid) is calibrated with that prior (MAP).
struct TwinAccuracySummary {
  GeometricTolerances tolerances;
  std::size_t candidates = 0;
  RunSummary chosen;        ///< GA on the accuracy criterion, seed_runs seeds
  RunSummary random_map;    ///< 2 x seed_runs random 8-subsets of the candidates, MAP fit
  RunSummary random_plain;  ///< the same sets with the plain fit (no prior: today's)
  double grid_map_m = -1;   ///< the 100-point grid with the prior
  double predicted_m = -1;  ///< the plan's predicted mean error of the chosen sets (mean over seeds)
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
  RobotDescription::Box box_base;          ///< the working box they were chosen in (Fig. 13's axes)
  double ga_seconds_k8 = 0;
  RunSummary ga8_seeds, random8_sets;  ///< k = 8 over seed_runs GA seeds and 2 x seed_runs random sets
  TwinAccuracySummary accuracy8;  ///< empty (runs 0) unless options.accuracy
  /// Residuals of a geometric calibration on a 7 x 7 x 6 grid of the box (about 60 mm apart, as
  /// the real Motoman poses): how smooth the twin's errors are that the geometric model misses.
  calib::ResidualStructure residuals;
  std::vector<std::pair<std::size_t, double>> ga_curve_k8, exchange_curve_k8, es_curve_k8;  ///< evaluations -> best O1
  const SelectionRow& find(int k, const std::string& stage) const;
  double mean_random_oi(int k) const;
};

SelectionExperimentResult run_selection_experiment(const SelectionExperimentOptions& o);
std::string format_selection_table(const SelectionExperimentResult& r);
/// Fig. 12 (OI vs error) and Fig. 13 (GA points in 3-D) into `dir`; returns the PNG paths.
std::vector<std::string> write_fig12_13(const SelectionExperimentResult& r, const std::string& dir);

/// Point selection on real measurements, with no simulator in the loop: the measured poses are split
/// at random (seeded) into candidates and a held-out test set. For each k: random k-subsets of the
/// candidates, the GA and the exchange over the candidates (CandidateSelectionProblem); every chosen
/// set is calibrated (geometric) from its own measurements and verified on the held-out poses;
/// the calibration from all candidates is the reference.
struct CandidateExperimentOptions {
  std::string robot_path, measurements_path;
  unsigned seed = 2022;
  double test_fraction = 1.0 / 3.0;
  std::vector<int> ks{6, 8, 12, 20};
  int random_sets = 200;
  int optimiser_runs = 10;  ///< GA and exchange runs (seeds) per k
  int generations = 1000;
  bool o4 = true;  ///< also choose by O4 (GA and exchange rows "o4-ga", "o4-exch")
  /// The accuracy criterion models the unmodelled error as the smooth field estimated from the
  /// residuals of the all-candidates calibration (fit_unmodelled_field); rows "accw-ga",
  /// "accw-exch", "accw-ga+x" also choose with the independent model, for comparison. Off: the
  /// description's tolerances as they are.
  bool field_from_candidates = true;
  bool independent_rows = true;
  bool quiet = false;
};

struct CandidateRow {
  int k = 0;
  std::string set;           ///< "random", "ga", "exchange", "all"; "acc-ga", "acc-exch", "acc-ga+x" (accuracy criterion; "accw-": independent unmodelled errors); "o4-ga", "o4-exch"
  double oi = 0;             ///< O1, mean over the sets (random) or seeds (GA, exchange)
  double error_mean_m = -1;  ///< mean error on the held-out poses, mean over the sets or seeds
  double error_median_m = -1;  ///< their median
  double predicted_mean_m = -1;  ///< accuracy criterion: the plan's predicted mean error (mean over seeds)
  double error_p10_m = -1, error_p90_m = -1;  ///< 10th and 90th percentile over the sets or seeds
  double error_min_m = -1, error_max_m = -1;  ///< smallest and largest
  int sets = 1, failed = 0;  ///< sets (or seeds) calibrated, calibrations that failed
};

struct CandidateExperimentResult {
  std::size_t candidates = 0, test = 0;
  std::size_t identifiable = 0;  ///< parameters O1 is computed over
  calib::ResidualStructure residuals;  ///< of the all-candidates calibration, over all poses
  calib::UnmodelledField field;        ///< estimated from the candidates (field_from_candidates)
  std::vector<CandidateRow> rows;
  struct SetPoint {
    int k;
    std::string set;  ///< "random", "ga", "exchange"
    double oi, error_m;
  };
  std::vector<SetPoint> sets;  ///< every calibrated set, for the O1-vs-error plot
  /// The plan (accuracy criterion only): predicted mean held-out error of greedy nested sets
  /// against k, and its floor (a perfect geometric estimate); empty without tolerances.
  std::vector<calib::SelectionPlanPoint> plan_curve;
  double plan_floor_m = 0;
  const CandidateRow& find(int k, const std::string& set) const;
};

CandidateExperimentResult run_candidate_experiment(const CandidateExperimentOptions& o);
std::string format_candidate_table(const CandidateExperimentResult& r);
/// Several splits (one result per split seed): per k and chosen set, the held-out error against
/// the same split's random median and all-candidates error, as the mean and the worst over the
/// splits (the acceptance of few-pose selection is judged over splits, not on one).
std::string format_split_summary(const std::vector<CandidateExperimentResult>& splits, const std::vector<unsigned>& seeds);
/// Fig. 12 on real data (O1 vs held-out error of every set) as CSV + gnuplot PNG in `dir`;
/// returns the PNG path ("" if gnuplot is missing; the CSV is always written).
std::string write_candidate_fig12(const CandidateExperimentResult& r, const std::string& dir);

/// The plan as a plot: predicted mean verification error against the number of poses, its floor,
/// the target and the chosen k, and (optional) measured errors per k to compare with.
struct PlanPlot {
  std::string title;
  std::vector<calib::SelectionPlanPoint> curve;
  double floor_m = 0;
  double target_m = 0;  ///< <= 0: none
  int chosen_k = 0;     ///< 0: none
  struct Measured {
    int k;
    std::string set;  ///< legend entry
    double error_m;
  };
  std::vector<Measured> measured;
  double all_m = -1;  ///< < 0: no all-candidates reference
};
/// The plan's curve as CSV (k, predicted_mean_mm, model_rms_mm), the floor in a comment.
void write_plan_curve(const std::string& csv, const std::vector<calib::SelectionPlanPoint>& curve, double floor_m);
/// Writes `csv` (write_plan_curve; the measured points in `csv`.measured.csv)
/// always and `png` with gnuplot; returns `png`, or "" if gnuplot is missing or failed.
std::string write_plan_plot(const PlanPlot& p, const std::string& csv, const std::string& png);
/// The plan of the candidate experiment against what the chosen sets measured: plan_real.csv and
/// plan_real.png in `dir` ("" without a plan or without gnuplot).
std::string write_candidate_plan(const CandidateExperimentResult& r, const std::string& dir);

}  // namespace pa10::experiments
