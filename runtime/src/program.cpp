// Cartesian programs of the real-time loop: interpolation, the CSV file, generated programs.
#include "pa10/io/csv.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/runtime/rt_loop.hpp"
#include "pa10/runtime/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace pa10::runtime {

// ---------------------------------------------------------------------------------------------
// Programs

Vector3d CartesianProgram::at(double t_s) const noexcept {
  if (waypoints.empty()) return Vector3d::Zero();
  if (t_s <= waypoints.front().t_s) return waypoints.front().p_m;
  if (t_s >= waypoints.back().t_s) return waypoints.back().p_m;
  // Binary search: bounded (log2 of the program length), no allocation.
  std::size_t lo = 0, hi = waypoints.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (waypoints[mid].t_s <= t_s ? lo : hi) = mid;
  }
  const auto& a = waypoints[lo];
  const auto& b = waypoints[hi];
  const double s = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.p_m + s * (b.p_m - a.p_m);
}

CartesianProgram load_program(const std::string& path) { return program_from_table(io::read_csv(path)); }

CartesianProgram program_from_table(const io::CsvTable& t) {
  const std::string& path = t.origin;
  const int ct = t.column("t_s");
  const auto pos = io::positions_from(t);
  const int cm = t.has_column("measure") ? t.column("measure") : -1;
  const int ci = t.has_column("point_id") ? t.column("point_id") : -1;
  CartesianProgram p;
  for (std::size_t r = 0; r < t.size(); ++r) {
    Waypoint w;
    w.t_s = t.number(r, ct);
    w.p_m = pos[r];
    if (cm >= 0) {
      const double m = t.number(r, cm);
      if (m != 0.0 && m != 1.0) throw FileError(path, t.lines[r], "measure", "must be 0 or 1");
      w.measure = m == 1.0;
    }
    w.point_id = ci >= 0 ? static_cast<int>(t.number(r, ci)) : static_cast<int>(r);
    if (r == 0 && w.t_s != 0.0) throw FileError(path, t.lines[r], "t_s", "the first waypoint must be at t_s = 0");
    if (r > 0 && !(w.t_s > p.waypoints.back().t_s)) {
      throw FileError(path, t.lines[r], "t_s", "times must increase strictly (previous " + std::to_string(p.waypoints.back().t_s) + ")");
    }
    p.waypoints.push_back(w);
  }
  if (p.waypoints.empty()) throw FileError(path, 0, "", "no waypoints");
  return p;
}

void save_program(const std::string& path, const CartesianProgram& p) {
  io::CsvWriter w(path, {"t_s", "x_mm", "y_mm", "z_mm", "measure", "point_id"});
  w.comment("pa10cal Cartesian program: timed waypoints (tracker frame), linear interpolation at 2 ms");
  for (const auto& q : p.waypoints) {
    w.row({q.t_s, q.p_m.x() * 1e3, q.p_m.y() * 1e3, q.p_m.z() * 1e3, q.measure ? 1.0 : 0.0, static_cast<double>(q.point_id)});
  }
  w.sync();
}

namespace {
/// Inverse of the quintic smoothstep on [0, 1] (bisection; offline only).
double quintic_inverse(double s) {
  double lo = 0, hi = 1;
  for (int i = 0; i < 60; ++i) {
    const double m = 0.5 * (lo + hi);
    (quintic(m) < s ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

CartesianProgram program_through(const std::vector<Vector3d>& targets, double speed_m_s, int measure_every) {
  if (targets.empty()) throw Error("program_through: no targets");
  if (!(speed_m_s > 0)) throw Error("program_through: speed must be positive");
  // Legs run from stop to stop (the first and last targets are stops too); along a leg the
  // path is the polyline through the targets, timed by a quintic smoothstep of its arc length so
  // that the arm starts and stops without a velocity step. Peak speed 1.875 L / T = speed_m_s.
  std::vector<std::size_t> stops{0};
  for (std::size_t i = 1; i + 1 < targets.size(); ++i) {
    if (measure_every > 0 && i % static_cast<std::size_t>(measure_every) == 0) stops.push_back(i);
  }
  if (targets.size() > 1) stops.push_back(targets.size() - 1);
  CartesianProgram p;
  double t = 0;
  auto push = [&](double time, const Vector3d& x, bool measure, int id) { p.waypoints.push_back({time, x, measure, id}); };
  push(0.0, targets[0], measure_every > 0, 0);
  constexpr int kSub = 16;  // sub-waypoints per polyline segment
  for (std::size_t l = 0; l + 1 < stops.size(); ++l) {
    const std::size_t a = stops[l], b = stops[l + 1];
    double L = 0;
    for (std::size_t i = a; i < b; ++i) L += (targets[i + 1] - targets[i]).norm();
    if (L < 1e-9) continue;
    const double T = std::max(0.05, 1.875 * L / speed_m_s);
    double s0 = 0;
    for (std::size_t i = a; i < b; ++i) {
      const double seg = (targets[i + 1] - targets[i]).norm();
      for (int k = 1; k <= kSub; ++k) {
        const double f = static_cast<double>(k) / kSub;
        const double s = (s0 + f * seg) / L;
        const double time = t + T * quintic_inverse(std::min(1.0, s));
        const bool end = k == kSub;
        const bool is_stop = end && i + 1 == b;
        push(std::max(time, p.waypoints.back().t_s + 1e-6), targets[i] + f * (targets[i + 1] - targets[i]),
             is_stop && measure_every > 0, end ? static_cast<int>(i + 1) : -1);
      }
      s0 += seg;
    }
    t += T;
  }
  return p;
}

}  // namespace pa10::runtime
