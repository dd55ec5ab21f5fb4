#pragma once
/// @file validation.hpp
/// A calibration checked against a new campaign (docs/validation.md, `pa10cal validate`): the
/// new campaign's tracker station is fitted (station.hpp), each pose predicted by a station
/// that did not see it, the errors summarised against the calibration's own predicted sigma,
/// and the arm's parameter groups tested for a change (a joint's zero, a link, the tool).
#include "pa10/calib/iso9283.hpp"
#include "pa10/calib/station.hpp"
#include "pa10/compensator/stats.hpp"

#include <string>
#include <vector>

namespace pa10::calib {

struct ValidationOptions {
  Registration registration = Registration::kRigid;
  /// Rows (0-based) the station is fitted on, the others evaluated; empty: every pose evaluated
  /// with a station fitted on all the others (leave-one-out).
  std::vector<int> register_on;
  bool detect_changes = true;
  /// The change tests' family-wise false-alarm rate: over all the groups tested, an unchanged
  /// arm whose errors are as the calibration predicts has a group named with this probability.
  double change_alpha = 0.01;
  int max_changes = 3;  ///< named at most (forward selection)
};

struct PoseCheck {
  int row = 0, line = 0, pose_id = -1;
  Vector3d measured_m = Vector3d::Zero();  ///< the reading (tracker_new)
  Vector3d error_m = Vector3d::Zero();     ///< reading - prediction
  double sigma_m = 0;                      ///< predictive 1 sigma per axis (the calibration's and the station's)
  bool registration = false;               ///< fitted the station (register_on), not evaluated
};

/// One parameter group's test: does letting it move explain the new campaign's errors better
/// than the calibration with its uncertainty allows?
struct ChangeTest {
  std::string group;     ///< "j2_zero", "j3_link", "tool"
  std::string label;     ///< "joint 2 (L) zero"
  std::vector<std::string> parameters;  ///< what `estimate` holds ("dq2", "j3_d", ...)
  std::vector<bool> angle;              ///< per parameter: rad (else m)
  int rank = 0;          ///< directions the poses can see beside the station (0: not testable)
  Eigen::VectorXd estimate, std;  ///< the change and its 1 sigma (rad or m)
  double statistic = 0;  ///< chi-square with `rank` degrees of freedom
  double p_value = 1;
  bool named = false;
  double explained = 0;  ///< the share of the residual's (whitened) sum of squares it explains
};

struct Validation {
  Registration registration = Registration::kRigid;
  bool leave_one_out = true;
  std::vector<PoseCheck> poses;
  Summary errors;             ///< |error| of the evaluated poses
  int evaluated = 0;
  /// Share of the evaluated error components within 1 and 2 predicted sigma (a Gaussian: 0.683
  /// and 0.954; below: the calibration is over-confident).
  double within_1sigma = 0, within_2sigma = 0;
  Station station;            ///< fitted on every registration pose (all, for leave-one-out)
  /// Poses measured more than once (the same point_id, or the same joints): AP and RP in the
  /// tracker frame against the calibration's prediction there.
  std::vector<iso9283::PositionResult> repeated;
  std::vector<ChangeTest> tests;    ///< every group, beside the station and the named ones
  std::vector<ChangeTest> changes;  ///< the named ones, fitted together
  double p_threshold = 0;           ///< change_alpha / the testable groups
};

Validation validate(const Calibration& c, const std::vector<Measurement>& m, const ValidationOptions& o = {});

/// `n` rows that pin a rigid station best for the whole campaign (greedy: each next the one
/// that most lowers the station's mean position variance over the campaign's readings), sorted:
/// `--register-on N`.
std::vector<int> spread_rows(const std::vector<Measurement>& m, int n);

}  // namespace pa10::calib

namespace pa10::calib {

/// What `pa10cal validate` prints: the station, the errors (mean, median, p95, max), the
/// predicted sigma's honesty, AP and RP of the repeated poses, and the change tests (the named
/// groups with their sizes, then the closest of the others).
std::string format_validation(const Validation& v);
/// A per-pose CSV: row, line, pose_id, the reading and the error (mm), |error|, the predicted
/// sigma, whether the pose fitted the station.
void write_validation_poses(const std::string& path, const Validation& v);
/// A self-contained HTML page (inline SVG, no scripts): the summary and a map of the error over
/// the workspace (the readings seen from above and from the side, coloured by |error|).
std::string validation_page(const Validation& v, const std::string& title);

}  // namespace pa10::calib
