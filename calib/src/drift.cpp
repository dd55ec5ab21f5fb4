// Building the drift model: sessions, change points, spline knots (pa10/calib/drift.hpp).
#include "pa10/calib/drift.hpp"
#include "robust.hpp"

#include "pa10/compensator/errors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace pa10::calib {

std::vector<std::size_t> detect_change_points(const std::vector<Vector3d>& x, const std::vector<double>& w, const ChangePointOptions& o) {
  const std::size_t n = x.size();
  if (w.size() != n) throw Error("detect_change_points: " + std::to_string(w.size()) + " weights for " + std::to_string(n) + " values");
  const std::size_t L = static_cast<std::size_t>(std::max(1, o.min_segment));
  if (n < 2 * L) return {};
  // The series' spread per axis, robustly (1.4826 MAD about the median), as the penalty's unit: a
  // break must stand out against everything the series does, not only against its noise from
  // one time to the next (residuals of a model that misses a smooth error of the posture change
  // slowly with a campaign that sweeps the workspace, and are no drift).
  std::vector<double> d;
  double var = 0;
  for (int a = 0; a < 3; ++a) {
    d.clear();
    for (std::size_t i = 0; i < n; ++i) d.push_back(x[i][a]);
    const double med = median_of(d);
    for (auto& v : d) v = std::abs(v - med);
    const double mad = median_of(d) * 1.4826;
    var += mad * mad / 3;
  }
  var = std::max(var, 1e-24);
  // Prefix sums of w, w x, w |x|^2: the cost of segment [a, b) is sum w |x - mean|^2 / var.
  std::vector<double> S0(n + 1, 0), S2(n + 1, 0);
  std::vector<Vector3d> S1(n + 1, Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    S0[i + 1] = S0[i] + w[i];
    S1[i + 1] = S1[i] + w[i] * x[i];
    S2[i + 1] = S2[i] + w[i] * x[i].squaredNorm();
  }
  auto cost = [&](std::size_t a, std::size_t b) {
    const double sw = S0[b] - S0[a];
    if (!(sw > 0)) return 0.0;
    const Vector3d s1 = S1[b] - S1[a];
    return (S2[b] - S2[a] - s1.squaredNorm() / sw) / var;
  };
  // The mean weight normalises the penalty (weights below 1 are the loss's down-weighting).
  const double wmean = S0[n] / static_cast<double>(n);
  const double beta = o.penalty * 3.0 * std::log(static_cast<double>(n)) * wmean;
  std::vector<double> F(n + 1, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> from(n + 1, 0);
  F[0] = -beta;
  for (std::size_t b = L; b <= n; ++b) {
    for (std::size_t a = 0; a + L <= b; ++a) {
      if (!std::isfinite(F[a]) || (a > 0 && a < L)) continue;
      const double f = F[a] + cost(a, b) + beta;
      if (f < F[b]) {
        F[b] = f;
        from[b] = a;
      }
    }
  }
  std::vector<std::size_t> starts;
  for (std::size_t b = n; b > 0;) {
    const std::size_t a = from[b];
    if (a > 0) starts.push_back(a);
    b = a;
  }
  std::reverse(starts.begin(), starts.end());
  return starts;
}

namespace {

using io::times_of;

std::vector<double> distinct(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

Drift spec(Drift::Kind kind, const std::string& col) {
  Drift d;
  d.kind = kind;
  d.time_column = col;
  return d;
}

}  // namespace

Drift sessions_from_column(const std::vector<Measurement>& m, const std::string& col) {
  const std::vector<double> t = times_of(m, col);
  // Each session's time range; they must not interleave.
  std::map<int, std::pair<double, double>> range;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (m[i].session < 0) throw Error("drift: the measurement of line " + std::to_string(m[i].line) + " has no session");
    auto [it, fresh] = range.emplace(m[i].session, std::make_pair(t[i], t[i]));
    if (!fresh) {
      it->second.first = std::min(it->second.first, t[i]);
      it->second.second = std::max(it->second.second, t[i]);
    }
  }
  std::vector<std::pair<double, double>> r;
  for (const auto& [id, tr] : range) r.push_back(tr);
  std::sort(r.begin(), r.end());
  Drift d = spec(Drift::Kind::kSessions, col);
  d.source = "the file's session column (" + std::to_string(r.size()) + " sessions)";
  for (std::size_t k = 1; k < r.size(); ++k) {
    if (r[k].first <= r[k - 1].second) {
      for (std::size_t i = 0; i < m.size(); ++i) {
        if (t[i] == r[k].first) {
          throw Error("drift: line " + std::to_string(m[i].line) + ": session " + std::to_string(m[i].session) +
                      " begins before the one before it in time has ended (sessions are spans of the campaign's " + col + ")");
        }
      }
    }
    d.times.push_back(0.5 * (r[k - 1].second + r[k].first));
  }
  if (d.times.empty()) d.kind = Drift::Kind::kNone;
  return d;
}

Drift detect_sessions(const std::vector<Measurement>& m, const std::vector<RowFit>& rows, const std::string& col,
                      const ChangePointOptions& o) {
  if (rows.size() != m.size()) throw Error("detect_sessions: " + std::to_string(rows.size()) + " residuals for " + std::to_string(m.size()) + " measurements");
  const std::vector<double> t = times_of(m, col);
  const std::vector<double> u = distinct(t);
  std::vector<Vector3d> x(u.size(), Vector3d::Zero());
  std::vector<double> w(u.size(), 0.0);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const auto k = static_cast<std::size_t>(std::lower_bound(u.begin(), u.end(), t[i]) - u.begin());
    const double wi = std::isfinite(rows[i].standardized) ? rows[i].weight : 0.0;
    x[k] += wi * rows[i].residual_m;
    w[k] += wi;
  }
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (w[k] > 0) x[k] /= w[k];
  }
  Drift d = spec(Drift::Kind::kSessions, col);
  for (std::size_t s : detect_change_points(x, w, o)) d.times.push_back(0.5 * (u[s - 1] + u[s]));
  d.source = "detected (" + std::to_string(d.times.size() + 1) + " sessions, change points of the rigid fit's residuals)";
  if (d.times.empty()) d.kind = Drift::Kind::kNone;
  return d;
}

Drift spline_drift(const std::vector<Measurement>& m, const std::string& col, int intervals) {
  if (intervals < 1) throw Error("drift: a spline needs one interval at least, not " + std::to_string(intervals));
  const std::vector<double> u = distinct(times_of(m, col));
  if (u.size() < 2) throw Error("drift: a spline needs two distinct times at least");
  Drift d = spec(Drift::Kind::kSpline, col);
  const int k = std::min<int>(intervals, static_cast<int>(u.size()) - 1);
  for (int j = 0; j <= k; ++j) {
    const double pos = static_cast<double>(j) * static_cast<double>(u.size() - 1) / k;
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, u.size() - 1);
    d.times.push_back(u[lo] + (pos - static_cast<double>(lo)) * (u[hi] - u[lo]));
  }
  d.source = std::to_string(k) + " intervals at the quantiles of the campaign's " + col;
  return d;
}

std::string DriftChoice::to_string() const {
  switch (kind) {
    case Kind::kOff: return "off";
    case Kind::kNone: return "none";
    case Kind::kAuto: return "auto";
    case Kind::kSessions: return "sessions";
    case Kind::kSpline: return intervals > 0 ? "spline:" + std::to_string(intervals) : "spline";
  }
  return "?";
}

DriftChoice parse_drift_choice(const std::string& s) {
  DriftChoice c;
  if (s == "off") c.kind = DriftChoice::Kind::kOff;
  else if (s == "none") c.kind = DriftChoice::Kind::kNone;
  else if (s == "auto") c.kind = DriftChoice::Kind::kAuto;
  else if (s == "sessions") c.kind = DriftChoice::Kind::kSessions;
  else if (s == "spline") c.kind = DriftChoice::Kind::kSpline;
  else if (s.rfind("spline:", 0) == 0) {
    c.kind = DriftChoice::Kind::kSpline;
    std::size_t used = 0;
    try {
      c.intervals = std::stoi(s.substr(7), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != s.size() - 7 || c.intervals < 1) throw Error("--drift " + s + ": spline:K takes K >= 1 intervals");
  } else {
    throw Error("unknown drift '" + s + "' (off | none | auto | sessions | spline | spline:K)");
  }
  return c;
}

DriftExtent drift_extent(const Drift& d, const std::vector<Measurement>& m) {
  DriftExtent e;
  if (!d.active()) return e;
  double ss = 0;
  int n = 0;
  for (const auto& y : m) {
    const double t = io::time_of(y, d.time_column);
    if (!std::isfinite(t)) continue;
    const DriftVector v = d.at(t);
    e.max_translation_m = std::max(e.max_translation_m, v.head<3>().norm());
    e.max_rotation_rad = std::max(e.max_rotation_rad, v.segment<3>(3).norm());
    e.max_scale = std::max(e.max_scale, std::abs(v[6]));
    ss += v.head<3>().squaredNorm();
    ++n;
  }
  e.rms_translation_m = n ? std::sqrt(ss / n) : 0.0;
  return e;
}

}  // namespace pa10::calib
