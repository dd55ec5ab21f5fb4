#pragma once
/// @file drift.hpp
/// The campaign's drift: how the tracker-to-base registration moves over the time of a campaign
/// (the tracker warming up, its air compensation, the stand settling), kept apart from the arm's
/// own error. docs/calibration.md, "Drift", has the model and how it is chosen.
///
/// Frames: the calibration's T_tracker_base is the registration at the reference time t_ref (the
/// campaign's last measurement: the state the cell is in when it is used). A point p, in the
/// tracker frame as it was at t_ref, is read at time t as
///   p_t = p + d(t) + w(t) x (p - c) + s(t) (p - c)
/// with d a translation [m], w a small rotation vector [rad], s a scale (the air compensation's
/// error) and c the campaign's centroid in the tracker frame (so that a rotation does not also
/// move the workspace). The model is first order in w and s: 2 um at 2 mrad and 1 m. A probe's
/// orientation is read as exp(w(t)) R. The robot's base frame never drifts: the compensator works
/// there, so the drift never reaches the loop.
///
/// The drift over time, d(t), w(t), s(t) as one 7-vector v(t) = [d, w, s]:
///  - none: 0 (a rigid registration);
///  - sessions: one v per session, constant within it; session k starts at times[k - 1]; the last
///    session is the reference (v = 0);
///  - spline: linear between knots times[0..K] (constant beyond), the last knot the reference.
#include "pa10/io/csv.hpp"
#include "pa10/compensator/errors.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace pa10::io {

using DriftVector = Eigen::Matrix<double, 7, 1>;  ///< [dx, dy, dz (m), wx, wy, wz (rad), s]

/// A point p of the reference frame as read under drift v about centre c: p + d + w x (p - c) + s (p - c).
inline Vector3d drifted(const DriftVector& v, const Vector3d& c, const Vector3d& p) {
  const Vector3d r = p - c;
  return p + v.head<3>() + v.segment<3>(3).cross(r) + v[6] * r;
}

struct Drift {
  enum class Kind { kNone, kSessions, kSpline };
  Kind kind = Kind::kNone;
  std::string time_column;        ///< "pose_id" or "t_s": the unit of every time here
  double reference_time = 0;      ///< t_ref: where the calibration's registration holds
  Vector3d centre_m = Vector3d::Zero();
  bool scale = true;              ///< s estimated (else 0)
  /// Sessions: the start of sessions 1..K-1 (ascending); spline: the knots, ascending.
  std::vector<double> times;
  std::vector<DriftVector> values;  ///< one per session / knot; the last is 0
  std::vector<DriftVector> stds;    ///< their 1 sigma (0: not estimated)
  /// Where the sessions came from ("detected", "the file's session column") or how the knots were placed.
  std::string source;

  bool active() const { return kind != Kind::kNone && !values.empty(); }
  /// The session holding time t (sessions only).
  int session_of(double t) const {
    return static_cast<int>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
  }
  /// The drift at time t (NaN: at the reference time).
  DriftVector at(double t) const {
    if (!active() || !std::isfinite(t)) return DriftVector::Zero();
    if (kind == Kind::kSessions) return values[static_cast<std::size_t>(std::min<int>(session_of(t), static_cast<int>(values.size()) - 1))];
    if (t <= times.front()) return values.front();
    if (t >= times.back()) return values.back();
    const auto k = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    const double a = (t - times[k]) / (times[k + 1] - times[k]);
    return (1 - a) * values[k] + a * values[k + 1];
  }
  /// A point of the reference frame as the tracker reads it at t.
  Vector3d apply(const Vector3d& p, double t) const { return drifted(at(t), centre_m, p); }
  /// A reading at t moved to the reference frame (the inverse of apply, exact for the model).
  Vector3d remove(const Vector3d& p_t, double t) const {
    const DriftVector v = at(t);
    if (v.isZero()) return p_t;
    const Vector3d w = v.segment<3>(3);
    Eigen::Matrix3d A = (1 + v[6]) * Eigen::Matrix3d::Identity();
    A(0, 1) -= w.z(); A(0, 2) += w.y();
    A(1, 0) += w.z(); A(1, 2) -= w.x();
    A(2, 0) -= w.y(); A(2, 1) += w.x();
    return centre_m + A.inverse() * (p_t - centre_m - v.head<3>());
  }
};

/// The time of a measurement in `column` ("pose_id" or "t_s"); NaN where it has none.
inline double time_of(const Measurement& m, const std::string& column) {
  if (column == "t_s") return m.t_s;
  if (column == "pose_id") return m.pose_id >= 0 ? static_cast<double>(m.pose_id) : std::nan("");
  return std::nan("");
}

/// Every measurement's time in `column`; throws pa10::Error naming the line of one without.
inline std::vector<double> times_of(const std::vector<Measurement>& m, const std::string& column) {
  std::vector<double> t(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    t[i] = time_of(m[i], column);
    if (!std::isfinite(t[i])) throw Error("the measurement of line " + std::to_string(m[i].line) + " has no " + column);
  }
  return t;
}

/// The time column every measurement has: "t_s" where all have it, else "pose_id", else "".
inline std::string time_column_of(const std::vector<Measurement>& m) {
  if (m.empty()) return "";
  if (std::all_of(m.begin(), m.end(), [](const Measurement& x) { return x.has_time(); })) return "t_s";
  if (std::all_of(m.begin(), m.end(), [](const Measurement& x) { return x.pose_id >= 0; })) return "pose_id";
  return "";
}

inline std::string to_string(Drift::Kind k) {
  switch (k) {
    case Drift::Kind::kNone: return "none";
    case Drift::Kind::kSessions: return "sessions";
    case Drift::Kind::kSpline: return "spline";
  }
  return "?";
}

}  // namespace pa10::io
