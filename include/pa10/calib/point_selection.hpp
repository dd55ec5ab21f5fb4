#pragma once
/// @file point_selection.hpp
/// Choosing measuring points that maximise the observability index O1 (docs/observability.md):
/// the paper's genetic algorithm (Section V.B) and a DETMAX-style exchange over a candidate grid.
#include "pa10/calib/observability.hpp"
#include "pa10/compensator/ik.hpp"

#include <cstdint>
#include <functional>
#include <random>
#include <unordered_map>
#include <vector>

namespace pa10::calib {

struct Box {
  Vector3d lo_m, hi_m;  ///< corners in the box frame
};

/// The problem: a box (in a frame given by T_tracker_box), the nominal model, IK settings and
/// the column scaling of B (RMS per point over a 5x5x5 grid of the box; with `params` empty, the
/// parameters are those identifiable on that grid, threshold 1e-3). Points are coded as 3 x 8 bits (256 levels per axis across the box).
class PointSelectionProblem {
 public:
  PointSelectionProblem(const KinematicModel& nominal, const JointLimits& limits, const Vector7d& reference,
                        const Eigen::Isometry3d& T_tracker_box, const Box& box, const std::vector<int>& params);

  /// Position (box frame, m) of a 24-bit point code.
  Vector3d decode(std::uint32_t code) const;
  /// Point code nearest to a position in the box frame.
  std::uint32_t encode(const Vector3d& p_box) const;
  /// Fitness of a set of point codes: O1 of the (repaired) points. A point the nominal IK cannot
  /// reach within the joint limits is *repaired*: moved toward the box centre in eighths of the
  /// way until it is reachable. A point that stays unreachable contributes no rows, and the
  /// fitness is multiplied by (reachable / k)^2.
  double fitness(const std::vector<std::uint32_t>& codes);
  /// The code a point is repaired to (itself when reachable or irreparable).
  std::uint32_t repaired(std::uint32_t code);
  /// Joint angles (nominal IK from the reference posture) of a (repaired) point, false if unreachable.
  bool joints(std::uint32_t code, Vector7d& q);
  std::size_t evaluations() const { return evaluations_; }
  const ColumnScaling& scaling() const { return scaling_; }
  const Eigen::Isometry3d& T_tracker_box() const { return T_; }

 private:
  struct Entry {
    bool reachable;
    std::uint32_t repaired;
    Vector7d q;
    Eigen::Matrix<double, 3, Eigen::Dynamic> rows;
  };
  const Entry& entry(std::uint32_t code);
  KinematicModel model_;
  JointLimits limits_;
  Vector7d reference_;
  Eigen::Isometry3d T_;
  Box box_;
  ColumnScaling scaling_;
  std::unordered_map<std::uint32_t, Entry> cache_;
  std::size_t evaluations_ = 0;
  Eigen::MatrixXd B_;
};

struct GaSettings {
  int points = 8;
  int population = 6;
  int generations = 1000;
  double crossover_probability = 0.9;
  double mutation_probability = -1;  ///< per bit; < 0 means 1 / chromosome length
  unsigned seed = 1;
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

/// The paper's GA: population of chromosomes of k x 24 bits, tournament selection (2),
/// single-point crossover, bit-flip mutation, elitism (the best survives), fitness = O1.
SelectionResult select_points_ga(PointSelectionProblem& prob, const GaSettings& s,
                                 const std::vector<int>& snapshot_generations = {},
                                 const std::function<void(int, double)>& progress = {});

/// DETMAX-style exchange: start from k random candidates of a regular grid of the box
/// (`per_axis` levels), then repeatedly replace one point by the candidate that raises O1 most,
/// until no exchange helps or `max_evaluations` O1 evaluations are spent.
SelectionResult select_points_exchange(PointSelectionProblem& prob, int points, int per_axis,
                                       std::size_t max_evaluations, unsigned seed);

/// A (1+1) evolution strategy over the point coordinates: move one random point by a Gaussian
/// step (sigma relative to the box, adapted by the 1/5th success rule), keep the move if O1 does
/// not decrease; `max_evaluations` O1 evaluations; seeded.
SelectionResult select_points_es(PointSelectionProblem& prob, int points, std::size_t max_evaluations, unsigned seed);

/// k random point codes (uniform in the box): the paper's generation-0 sets.
std::vector<std::uint32_t> random_codes(int k, std::mt19937_64& rng);

}  // namespace pa10::calib
