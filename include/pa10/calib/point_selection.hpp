#pragma once
/// @file point_selection.hpp
/// Choosing measuring points that maximise the observability index O1 (docs/observability.md):
/// the paper's genetic algorithm (Section V.B) and a DETMAX-style exchange, either over positions
/// in a box (solved by the nominal IK) or over a finite set of candidate postures (poses planned
/// beforehand, or already measured).
#include "pa10/calib/observability.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/compensator/robot.hpp"

#include <cstdint>
#include <functional>
#include <random>
#include <unordered_map>
#include <vector>

namespace pa10::calib {

struct Box {
  Vector3d lo_m, hi_m;  ///< corners in the box frame
};

/// What the optimisers search: sets of k points, each coded in `bits_per_point()` bits, scored by
/// O1. Implemented for a box (PointSelectionProblem) and for a candidate list (CandidateSelectionProblem).
class SelectionProblem {
 public:
  virtual ~SelectionProblem() = default;
  virtual int bits_per_point() const = 0;
  /// O1 of the set (with the problem's penalties); counts one evaluation.
  virtual double fitness(const std::vector<std::uint32_t>& codes) = 0;
  /// The code a point is repaired to (itself when nothing needs repairing).
  virtual std::uint32_t repaired(std::uint32_t code) = 0;
  /// Every code that is a valid point, for exhaustive exchange passes.
  virtual std::vector<std::uint32_t> exchange_candidates(int per_axis) = 0;
  std::size_t evaluations() const { return evaluations_; }

 protected:
  std::size_t evaluations_ = 0;
};

/// The problem: a box (in a frame given by T_tracker_box), the nominal model, IK settings and
/// the column scaling of B (RMS per point over a 5x5x5 grid of the box; with `params` empty, the
/// parameters are those identifiable on that grid, threshold 1e-3). Points are coded as 3 x 8 bits (256 levels per axis across the box).
class PointSelectionProblem final : public SelectionProblem {
 public:
  PointSelectionProblem(const KinematicModel& nominal, const JointLimits& limits, const JointVector& reference,
                        const Eigen::Isometry3d& T_tracker_box, const Box& box, const std::vector<int>& params);

  /// Position (box frame, m) of a 24-bit point code.
  Vector3d decode(std::uint32_t code) const;
  /// Point code nearest to a position in the box frame.
  std::uint32_t encode(const Vector3d& p_box) const;
  /// Fitness of a set of point codes: O1 of the (repaired) points. A point the nominal IK cannot
  /// reach within the joint limits is *repaired*: moved toward the box centre in eighths of the
  /// way until it is reachable. A point that stays unreachable contributes no rows, and the
  /// fitness is multiplied by (reachable / k)^2.
  double fitness(const std::vector<std::uint32_t>& codes) override;
  /// The code a point is repaired to (itself when reachable or irreparable).
  std::uint32_t repaired(std::uint32_t code) override;
  int bits_per_point() const override { return 24; }
  /// The reachable points of a regular `per_axis`^3 grid of the box.
  std::vector<std::uint32_t> exchange_candidates(int per_axis) override;
  /// Joint angles (nominal IK from the reference posture) of a (repaired) point, false if unreachable.
  bool joints(std::uint32_t code, JointVector& q);
  const ColumnScaling& scaling() const { return scaling_; }
  const Eigen::Isometry3d& T_tracker_box() const { return T_; }

 private:
  struct Entry {
    bool reachable;
    std::uint32_t repaired;
    JointVector q;
    Eigen::Matrix<double, 3, Eigen::Dynamic> rows;
  };
  const Entry& entry(std::uint32_t code);
  KinematicModel model_;
  JointLimits limits_;
  JointVector reference_;
  Eigen::Isometry3d T_;
  Box box_;
  ColumnScaling scaling_;
  std::unordered_map<std::uint32_t, Entry> cache_;
  Eigen::MatrixXd B_;
};

/// What every selection among N candidate postures shares: a point is a candidate index, coded
/// in ceil(log2 N) bits and mapped to index (code * N) >> bits, so every index has one or two
/// codes; a candidate chosen twice counts once (the criteria then charge (distinct / k)^2).
class CandidateSetProblem : public SelectionProblem {
 public:
  explicit CandidateSetProblem(std::size_t n);
  int bits_per_point() const override { return bits_; }
  std::uint32_t repaired(std::uint32_t code) override { return code; }
  /// One code per candidate (`per_axis` is ignored).
  std::vector<std::uint32_t> exchange_candidates(int per_axis) override;
  /// Candidate index of a code.
  std::size_t index(std::uint32_t code) const;
  /// A code of candidate `i`.
  std::uint32_t code_of(std::size_t i) const;
  std::size_t size() const { return n_; }
  /// The distinct candidate indices of a set, in order of first appearance (valid until the
  /// next call; the fitness evaluations use it too).
  const std::vector<std::size_t>& distinct(const std::vector<std::uint32_t>& codes);

 private:
  std::size_t n_;
  int bits_;
  std::vector<char> seen_;
  std::vector<std::size_t> distinct_;
};

/// Selection among N candidate postures (a joints CSV: poses planned collision-free, or a
/// campaign already measured) by O1. The column scaling is the RMS per point over all
/// candidates; with `params` empty, the parameters are those the candidates identify
/// (threshold 1e-3).
class CandidateSelectionProblem final : public CandidateSetProblem {
 public:
  /// Which observability index is the fitness: O1 (the paper's) or O4 (noise amplification,
  /// sigma_n^2 / sigma_1; 0 while the set has fewer equations than parameters).
  enum class Index { kO1, kO4 };
  CandidateSelectionProblem(const KinematicModel& nominal, const std::vector<JointVector>& candidates,
                            const std::vector<int>& params, Index index = Index::kO1);
  /// The same over a stacked Jacobian of `candidates` postures with the same number of rows each
  /// (design_jacobian: a tool's reflectors and probe), its columns `params` (scaled by their RMS
  /// per candidate).
  CandidateSelectionProblem(const Eigen::MatrixXd& B, std::size_t candidates, const std::vector<int>& params, Index index = Index::kO1);
  double fitness(const std::vector<std::uint32_t>& codes) override;
  const ColumnScaling& scaling() const { return scaling_; }

 private:
  Index index_;
  ColumnScaling scaling_;
  Eigen::MatrixXd rows_;  ///< (per x N) x n scaled Jacobian of all candidates
  Eigen::MatrixXd B_;
  Eigen::Index per_ = 3;  ///< rows per candidate
};

/// Selection among N candidate postures by the accuracy a set gives (an I-optimal, or test-pose,
/// design in the sense of Klimchik et al.): the predicted position variance of the regularised
/// geometric calibration from the set, averaged over the work poses,
///   V(S) = mean_w trace(J_w C(S) J_w^T),  C(S) = (J_S^T J_S / noise^2 + diag(1 / prior^2))^-1,
/// with the prior and noise calibrate_geometric uses (geometric_settings). Fitness 1 / sqrt(V)
/// [1/m] (with a correlated unmodelled field, set_correlation: 1 / sqrt(E)), so the optimisers
/// maximise it like O1; the prior makes it defined for any k.
class AccuracySelectionProblem final : public CandidateSetProblem {
 public:
  /// `params`: the parameters the calibration estimates; `work`: where the robot will work
  /// (the candidates themselves when empty).
  AccuracySelectionProblem(const KinematicModel& model, const std::vector<JointVector>& candidates, const std::vector<JointVector>& work,
                           const std::vector<int>& params, const ParamVector& prior_std, double noise_m);
  double fitness(const std::vector<std::uint32_t>& codes) override;
  /// sqrt(V): the predicted RMS (3-D) error of the calibrated model at the work poses [m] from
  /// the distinct candidates of a set (the prior alone for an empty set), under the independent
  /// model whether or not a field is set.
  double predicted_rms_m(const std::vector<std::uint32_t>& codes);
  /// The predicted mean verification error at the work poses [m]: the mean |e| of a 3-D normal
  /// error with per-coordinate variance E / 3 (expected_square_error_m2); with the independent
  /// model, predicted_mean_error_m(predicted_rms_m, noise).
  double predicted_mean_m(const std::vector<std::uint32_t>& codes);
  double noise_m() const { return noise_; }
  /// The unmodelled error as a smooth field instead of independent per pose: correlation
  /// rho(d) = (1 - nugget) exp(-d^2 / (2 length^2)) between two tip positions d apart (rho(0) = 1),
  /// the same u per coordinate. The criterion becomes the expected mean square error at the work
  /// poses of the white-weighted MAP fit (what calibrate does) under that field:
  ///   E = 3u^2 + tr(C A C M) - 2 tr(C H),  A = J_S^T R_SS J_S / u^2 + P^-1,  H = sum_i J_i^T G_i,
  /// G_i = mean_w rho(c_i, w) J_w, the tip positions those of the constructor's model. `length_m`
  /// <= 0 switches back to the independent model.
  void set_correlation(double nugget, double length_m);
  bool correlated() const { return length_ > 0; }
  /// The expected mean square 3-D error at the work poses [m^2] (correlated model: E above; else 3u^2 + V).
  double expected_square_error_m2(const std::vector<std::uint32_t>& codes);

 private:
  double variance(const std::vector<std::size_t>& idx);
  double correlated_error(const std::vector<std::size_t>& idx);
  double length_ = 0;
  Eigen::MatrixXd rho_;   ///< N x N correlation of the candidates' unmodelled errors
  Eigen::MatrixXd g_;     ///< 3N x n: G_i = mean_w rho(c_i, w) J_w (scaled)
  Eigen::MatrixXd js_, rjs_;
  Eigen::MatrixXd work_rows_;  ///< 3W x n scaled Jacobian of the work poses
  std::vector<Vector3d> candidate_tips_, work_tips_;  ///< tip positions of the model
  Eigen::MatrixXd rows_;     ///< 3N x n Jacobian of all candidates, columns scaled
  Eigen::MatrixXd work_;     ///< n x n: mean over the work poses of J_w^T J_w (scaled)
  Eigen::VectorXd prior_info_;  ///< 1 / prior^2 per scaled column
  Eigen::MatrixXd info_;
  double noise_;
};

/// The accuracy criterion that calibrate_geometric's defaults imply for `robot`: its tolerances
/// as the prior, `unmodelled` as the noise, the parameters the workspace identifies (the set
/// the fit estimates). Throws pa10::Error when the description has no tolerances.
AccuracySelectionProblem accuracy_problem(const RobotDescription& robot, const KinematicModel& model,
                                          const std::vector<JointVector>& candidates, const std::vector<JointVector>& work = {});

/// The mean |e| of a 3-D error whose coordinates are independent N(0, s^2) with s^2 = unmodelled^2
/// + model_rms^2 / 3 (the calibrated model's error plus what the model cannot explain): the
/// predicted mean verification error of a calibration [m].
double predicted_mean_error_m(double model_rms_m, double unmodelled_m);

/// How many poses a calibration needs: the predicted mean verification error against k, for
/// the nested sets a greedy forward selection by the accuracy criterion builds (each k adds the
/// candidate that lowers the predicted variance most), and the smallest k whose prediction
/// reaches the target (0 when none does: the floor is what the geometric model cannot explain).
struct SelectionPlanPoint {
  int k = 0;
  double model_rms_m = 0;       ///< sqrt(V) of the set (correlated field: sqrt(max(E - 3u^2, 0)), the share above the field)
  double predicted_mean_m = 0;  ///< AccuracySelectionProblem::predicted_mean_m of the set
};
struct SelectionPlan {
  std::vector<SelectionPlanPoint> curve;
  std::vector<std::size_t> order;  ///< candidate indices in the order the greedy added them
  /// The prediction with a perfect model (k -> infinity): predicted_mean_error_m(0, u); with a
  /// correlated field, the prediction for all candidates (the fit also absorbs part of the field,
  /// so more poses can go below the independent model's floor).
  double floor_mean_m = 0;
  int chosen_k = 0;
};
SelectionPlan plan_selection(AccuracySelectionProblem& p, double unmodelled_m, int k_max, double target_mean_m);

struct GaOptions {
  int points = 8;
  int population = 6;
  int generations = 1000;
  double crossover_probability = 0.9;
  double mutation_probability = -1;  ///< per bit; < 0 means 1 / chromosome length
  unsigned seed = 1;
  /// Non-empty: the GA reports its progress through pa10::log (source "select-points"), with
  /// the best fitness under this name ("O1", "1/RMS").
  std::string progress_label;
  /// O1 evaluations of a run (the initial population and one per child and generation): the
  /// budget the other optimisers get when they are compared with the GA.
  std::size_t evaluations() const {
    return static_cast<std::size_t>(population) * static_cast<std::size_t>(generations + 1);
  }
};

struct SelectionHistory {
  int generation = 0;
  std::size_t evaluations = 0;
  double best = 0, mean = 0;
};

struct SelectionResult {
  std::vector<std::uint32_t> codes;  ///< best set
  double oi = 0;
  std::vector<SelectionHistory> history;
  /// Best set after selected generations (for the Fig. 12 experiment).
  std::vector<std::pair<int, std::vector<std::uint32_t>>> snapshots;
  double seconds = 0;
};

/// The paper's GA: population of chromosomes of k x bits_per_point() bits (24 in a box), tournament
/// selection (2), single-point crossover, bit-flip mutation, elitism (the best survives), fitness = O1.
SelectionResult select_points_ga(SelectionProblem& prob, const GaOptions& s,
                                 const std::vector<int>& snapshot_generations = {});

/// DETMAX-style exchange: start from k random candidates (in a box: a regular grid of `per_axis`
/// levels; otherwise the candidate list), then repeatedly replace one point by the candidate that
/// raises O1 most, until no exchange helps or `max_evaluations` O1 evaluations are spent.
SelectionResult select_points_exchange(SelectionProblem& prob, int points, int per_axis,
                                       std::size_t max_evaluations, unsigned seed);

/// The exchange's local search from a given set: passes of best single replacements until no
/// replacement raises the fitness or `budget` evaluations are spent; the result is never worse
/// than the start.
SelectionResult improve_by_exchange(SelectionProblem& prob, std::vector<std::uint32_t> set, int per_axis, std::size_t budget);

/// The exchange budget of select_points_ga_exchange among `candidates` for k points: 20 passes
/// (a pass tries every candidate at every position; the search usually stops after 2-4).
std::size_t polish_budget(int k, std::size_t candidates);

/// The GA, then the exchange's local search from the GA's best set (among candidates: per_axis
/// 0) with at most `exchange_budget` more evaluations. Never worse than the GA alone on the
/// fitness; the history continues the GA's (generation = last generation + exchange round).
SelectionResult select_points_ga_exchange(SelectionProblem& prob, const GaOptions& s, std::size_t exchange_budget);

/// A (1+1) evolution strategy over the point coordinates: move one random point by a Gaussian
/// step (sigma relative to the box, adapted by the 1/5th success rule), keep the move if O1 does
/// not decrease; `max_evaluations` O1 evaluations; seeded.
SelectionResult select_points_es(PointSelectionProblem& prob, int points, std::size_t max_evaluations, unsigned seed);

/// k random point codes (uniform in the box): the paper's generation-0 sets.
std::vector<std::uint32_t> random_codes(int k, std::mt19937_64& rng);
/// k distinct indices of 0..n-1, uniformly (a partial Fisher-Yates shuffle); k <= n.
std::vector<std::size_t> sample_distinct(std::size_t n, std::size_t k, std::mt19937_64& rng);
/// k random codes of `bits` bits each (uniform over the codes).
std::vector<std::uint32_t> random_codes(int k, int bits, std::mt19937_64& rng);

}  // namespace pa10::calib
