#pragma once
/// @file drift.hpp
/// Building the campaign's drift model (io/drift.hpp) from the measurements: sessions from the
/// file's `session` column or found by change-point detection on a rigid fit's residuals, and
/// spline knots over the campaign's time. The estimation itself is the calibration's
/// (identification.hpp, LmOptions::drift): the drift and the robot are fitted together.
/// docs/calibration.md, "Drift".
#include "pa10/calib/identification.hpp"

#include <string>
#include <vector>

namespace pa10::calib {

struct ChangePointOptions {
  int min_segment = 5;  ///< distinct times per session at least
  /// The penalty per break, in units of 3 ln(n) (a BIC for a 3-D mean; n the distinct times)
  /// times the series' variance per axis (robust: 1.4826 MAD about the median).
  double penalty = 2.0;
};

/// The breaks of a 3-D series in time order (one value per distinct time, with a weight): the
/// exact optimal partition of the weighted mean (dynamic programming, O(n^2)) with a penalty per
/// break. Returns the indices where a new segment starts (ascending, none: one segment).
std::vector<std::size_t> detect_change_points(const std::vector<Vector3d>& series, const std::vector<double>& weight,
                                              const ChangePointOptions& o = {});

/// The drift spec (no values) of sessions from the `session` column: each session starts midway
/// between its first time and the last time before it. Throws pa10::Error naming the line where
/// the sessions are not contiguous in time.
Drift sessions_from_column(const std::vector<Measurement>& m, const std::string& time_column);
/// Sessions found on the residuals (measured - model, one per measurement, with the loss's
/// weights) of a rigid fit: the series of the weighted mean residual per distinct time, its change
/// points, each session starting midway between its neighbours' times. Kind none without a break.
Drift detect_sessions(const std::vector<Measurement>& m, const std::vector<RowFit>& rows, const std::string& time_column,
                      const ChangePointOptions& o = {});
/// A spline over the campaign with `intervals` intervals: the knots at the quantiles of the
/// distinct times (the first and the last time the ends).
Drift spline_drift(const std::vector<Measurement>& m, const std::string& time_column, int intervals);

/// What `calibrate --drift` asks for, parsed: off (no time used at all) | none (a rigid
/// registration; the time still an input where a method takes it) | auto | sessions | spline[:K].
struct DriftChoice {
  enum class Kind { kOff, kNone, kAuto, kSessions, kSpline };
  Kind kind = Kind::kAuto;
  int intervals = 0;  ///< spline: 0 = chosen with the rest
  std::string to_string() const;
};
DriftChoice parse_drift_choice(const std::string& text);

/// The drift's size over the campaign, for the report: the largest and RMS translation at the
/// centre [m] and rotation [rad] over the measurements' times.
struct DriftExtent {
  double max_translation_m = 0, rms_translation_m = 0, max_rotation_rad = 0, max_scale = 0;
};
DriftExtent drift_extent(const Drift& d, const std::vector<Measurement>& m);

}  // namespace pa10::calib
