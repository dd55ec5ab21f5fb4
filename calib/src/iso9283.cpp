// ISO 9283 pose characteristics (include/pa10/calib/iso9283.hpp, docs/iso9283.md): the test
// poses, the evaluation and the plan's file (make_plan, which needs the IK and the compensator,
// is in iso9283_plan.cpp).
#include "pa10/calib/iso9283.hpp"

#include "pa10/compensator/rotation.hpp"

#include "pa10/compensator/errors.hpp"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <utility>

namespace pa10::calib::iso9283 {

Cube cube_in(const RobotDescription::Box& box) {
  const Vector3d size = box.hi_m - box.lo_m;
  return {0.5 * (box.lo_m + box.hi_m), std::min(0.75 * std::min(size.x(), size.y()), size.z())};
}

std::array<Vector3d, 5> test_poses(const Cube& cube) {
  const double h = 0.5 * cube.side_m;
  const Vector3d& c = cube.center_base_m;
  const Vector3d c1 = c + Vector3d(-h, -h, -h), c2 = c + Vector3d(h, -h, -h);
  const Vector3d c7 = c + Vector3d(-h, h, h), c8 = c + Vector3d(h, h, h);
  // 10 % of the diagonal from each corner, towards the opposite corner of its diagonal.
  const auto inset = [](const Vector3d& corner, const Vector3d& opposite) { return corner + 0.1 * (opposite - corner); };
  return {c, inset(c1, c8), inset(c2, c7), inset(c8, c1), inset(c7, c2)};
}

namespace {
// Sample mean and standard deviation (n - 1) of values.
std::pair<double, double> mean_std(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - m) * (x - m);
  return {m, v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0};
}
}  // namespace

PositionResult position_characteristics(const Vector3d& commanded, const std::vector<Vector3d>& attained) {
  PositionResult pr;
  pr.n = static_cast<int>(attained.size());
  pr.commanded_base_m = commanded;
  for (const auto& a : attained) pr.mean_base_m += a;
  pr.mean_base_m /= std::max(pr.n, 1);
  pr.ap_xyz_m = pr.mean_base_m - pr.commanded_base_m;  // 7.2.1
  pr.ap_m = pr.ap_xyz_m.norm();
  std::vector<double> l;  // 7.2.2
  for (const auto& a : attained) l.push_back((a - pr.mean_base_m).norm());
  std::tie(pr.l_mean_m, pr.s_l_m) = mean_std(l);
  pr.rp_m = pr.l_mean_m + 3.0 * pr.s_l_m;
  return pr;
}

Result evaluate(const std::vector<Visit>& visits) {
  Result r;
  std::array<std::vector<const Visit*>, 5> by_pose;
  std::set<std::pair<int, int>> seen;
  std::set<int> cycles;
  for (const auto& v : visits) {
    if (v.pose < 1 || v.pose > 5) throw Error("iso9283: pose number " + std::to_string(v.pose) + " is not 1..5");
    if (!seen.insert({v.cycle, v.pose}).second) {
      throw Error("iso9283: cycle " + std::to_string(v.cycle) + " visits P" + std::to_string(v.pose) + " twice");
    }
    by_pose[v.pose - 1].push_back(&v);
    cycles.insert(v.cycle);
  }
  r.cycles = static_cast<int>(cycles.size());
  for (int k = 0; k < 5; ++k) {
    auto& pr = r.poses[k];
    pr.pose = k + 1;
    const auto& vs = by_pose[k];
    pr.n = static_cast<int>(vs.size());
    if (pr.n < 2) throw Error("iso9283: P" + std::to_string(k + 1) + " has " + std::to_string(pr.n) + " visit(s); at least 2 are needed");
    std::vector<Vector3d> attained;
    for (const auto* v : vs) {
      if ((v->commanded_base_m - vs.front()->commanded_base_m).norm() > 1e-9) {
        throw Error("iso9283: P" + std::to_string(k + 1) + " has different commanded positions in cycles " +
                    std::to_string(vs.front()->cycle) + " and " + std::to_string(v->cycle));
      }
      attained.push_back(v->attained_base_m);
    }
    static_cast<PositionResult&>(pr) = position_characteristics(vs.front()->commanded_base_m, attained);
    pr.pose = k + 1;
    // Orientation, when every visit has one.
    pr.orientation = std::all_of(vs.begin(), vs.end(), [](const Visit* v) { return v->has_orientation; });
    if (pr.orientation) {
      Matrix3d S = Matrix3d::Zero();
      for (const auto* v : vs) S += v->attained_R_base;
      const Matrix3d mean = nearest_rotation(S);  // the chordal mean
      Vector3d sum = Vector3d::Zero(), sq = Vector3d::Zero();
      for (const auto* v : vs) {
        const Vector3d w = rotation_log(v->attained_R_base * mean.transpose());
        sum += w;
        sq += w.cwiseAbs2();
      }
      const Vector3d m = sum / pr.n;
      pr.s_abc_rad = ((sq - pr.n * m.cwiseAbs2()) / (pr.n - 1)).cwiseMax(0.0).cwiseSqrt();
      pr.rp_abc_rad = 3.0 * pr.s_abc_rad;
      pr.orientation_accuracy = std::all_of(vs.begin(), vs.end(), [](const Visit* v) { return v->has_commanded_orientation; });
      if (pr.orientation_accuracy) {
        pr.ap_abc_rad = rotation_log(mean * vs.front()->commanded_R_base.transpose());
      }
    }
  }
  // 7.4: the attained distance P2-P4 of every cycle that measured both.
  auto& d = r.distance;
  std::map<int, const Visit*> from, to;
  for (const auto* v : by_pose[d.from - 1]) from[v->cycle] = v;
  for (const auto* v : by_pose[d.to - 1]) to[v->cycle] = v;
  std::vector<double> D;
  for (const auto& [cyc, v] : from) {
    if (auto it = to.find(cyc); it != to.end()) D.push_back((v->attained_base_m - it->second->attained_base_m).norm());
  }
  d.n = static_cast<int>(D.size());
  d.commanded_m = (r.poses[d.from - 1].commanded_base_m - r.poses[d.to - 1].commanded_base_m).norm();
  if (d.n >= 2) {
    std::tie(d.mean_m, d.s_d_m) = mean_std(D);
    d.ad_m = d.mean_m - d.commanded_m;
    d.rd_m = 3.0 * d.s_d_m;
  }
  return r;
}

namespace {
std::vector<std::string> plan_columns(int joints) {
  std::vector<std::string> c{"visit", "cycle", "pose", "x_base_mm", "y_base_mm", "z_base_mm", "x_mm", "y_mm", "z_mm"};
  for (const auto& q : joint_columns(joints)) c.push_back(q);
  return c;
}
/// The joint count of a table: q1_rad, q2_rad, ... as long as they are there.
int joint_count_of(const CsvTable& t) {
  int n = 0;
  while (std::find(t.columns.begin(), t.columns.end(), "q" + std::to_string(n + 1) + "_rad") != t.columns.end()) ++n;
  return n;
}
}  // namespace

void write_plan(const std::string& path, const std::vector<PlanRow>& plan, const std::string& comment) {
  if (plan.empty()) throw FileError(path, 0, "", "an empty plan (no visits to write)");
  CsvWriter w(path, plan_columns(static_cast<int>(plan.front().q_rad.size())));
  if (!comment.empty()) w.comment(comment);
  for (const auto& r : plan) {
    std::vector<double> v{static_cast<double>(r.visit), static_cast<double>(r.cycle), static_cast<double>(r.pose)};
    for (int i = 0; i < 3; ++i) v.push_back(r.commanded_base_m[i] * 1e3);
    for (int i = 0; i < 3; ++i) v.push_back(r.commanded_tracker_m[i] * 1e3);
    for (Eigen::Index j = 0; j < r.q_rad.size(); ++j) v.push_back(r.q_rad[j]);
    w.row(v);
  }
  w.sync();
}

std::vector<PlanRow> plan_from(const CsvTable& t) {
  const int nj = joint_count_of(t);
  if (nj < 1) throw FileError(t.origin, 1, "q1_rad", "missing (a plan lists the joints of every pose)");
  const auto cols = plan_columns(nj);
  std::vector<int> ci;
  for (const auto& c : cols) ci.push_back(t.column(c));
  const auto integer = [&](std::size_t r, int k, int lo, int hi) {
    const double v = t.number(r, ci[k]);
    if (v != std::floor(v) || v < lo || v > hi) {
      throw FileError(t.origin, t.lines[r], cols[k], "must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return static_cast<int>(v);
  };
  std::vector<PlanRow> plan;
  std::array<const PlanRow*, 5> first{};
  for (std::size_t r = 0; r < t.size(); ++r) {
    PlanRow p;
    p.visit = integer(r, 0, 0, 1 << 30);
    if (p.visit != static_cast<int>(r)) {
      throw FileError(t.origin, t.lines[r], "visit", "must be " + std::to_string(r) + " (the row number: the campaign's point_id)");
    }
    p.cycle = integer(r, 1, 1, 1 << 30);
    p.pose = integer(r, 2, 1, 5);
    for (int i = 0; i < 3; ++i) p.commanded_base_m[i] = t.number(r, ci[3 + i]) * 1e-3;
    for (int i = 0; i < 3; ++i) p.commanded_tracker_m[i] = t.number(r, ci[6 + i]) * 1e-3;
    p.q_rad = JointVector::Zero(nj);
    for (int j = 0; j < nj; ++j) p.q_rad[j] = t.number(r, ci[static_cast<std::size_t>(9 + j)]);
    plan.push_back(p);
  }
  for (std::size_t r = 0; r < plan.size(); ++r) {
    const auto& p = plan[r];
    const PlanRow*& f = first[p.pose - 1];
    if (!f) {
      f = &p;
    } else if ((p.commanded_base_m - f->commanded_base_m).norm() > 1e-9 || (p.q_rad - f->q_rad).cwiseAbs().maxCoeff() > 1e-12) {
      throw FileError(t.origin, t.lines[r], "pose", "P" + std::to_string(p.pose) + " differs from its first visit (row " +
                                                        std::to_string(f->visit) + "): one pose, one commanded position and one joint set");
    }
  }
  return plan;
}

std::vector<Visit> measured_visits(const std::vector<PlanRow>& plan, const std::string& plan_origin, const CsvTable& m,
                                   const Eigen::Isometry3d& T, int* missing, int* others,
                                   const std::function<Matrix3d(const JointVector&)>& commanded_R_tracker) {
  for (const auto& p : plan) {
    const double d = (T * p.commanded_base_m - p.commanded_tracker_m).norm();
    if (d > 1e-6) {
      char b[64];
      std::snprintf(b, sizeof b, "%.3f mm", d * 1e3);
      throw FileError(plan_origin, 0, "x_mm",
                      std::string("visit ") + std::to_string(p.visit) + ": the tracker-frame target is " + b +
                          " from the base-frame target under this registration: the plan was made with another one (give the "
                          "--calibration or --robot the plan was made with)");
    }
  }
  const Eigen::Isometry3d base_from_tracker = T.inverse();
  (void)m.column("point_id");
  const int nj = plan.empty() ? 0 : static_cast<int>(plan.front().q_rad.size());
  const auto rows = measurements_from(m, nj);  // the one codec: columns, quaternions, ids checked
  const Matrix3d R_base_tracker = T.linear().transpose();
  std::vector<bool> seen(plan.size(), false);
  std::vector<Visit> v;
  if (others) *others = 0;
  for (const Measurement& row : rows) {
    if (row.smr != 0) {
      if (others) ++*others;
      continue;
    }
    const int pid = *row.point_id;
    if (pid < 0 || pid >= static_cast<int>(plan.size())) {
      throw FileError(m.origin, row.line, "point_id", "is not a visit of " + plan_origin + " (0.." + std::to_string(plan.size() - 1) + ")");
    }
    const auto& p = plan[static_cast<std::size_t>(pid)];
    const double dq = (row.q_rad - p.q_rad).cwiseAbs().maxCoeff();
    if (dq > 1e-3) {
      throw FileError(m.origin, row.line, "q1_rad..q" + std::to_string(nj) + "_rad",
                      "the joints differ from visit " + std::to_string(p.visit) + " of " + plan_origin + " by " + std::to_string(dq) +
                          " rad: these are not measurements of this plan");
    }
    if (seen[p.visit]) throw FileError(m.origin, row.line, "point_id", "visit " + std::to_string(p.visit) + " measured twice");
    seen[p.visit] = true;
    Visit vi{p.cycle, p.pose, p.commanded_base_m, base_from_tracker * row.p_tracker_m};
    if (row.has_orientation) {
      vi.has_orientation = true;
      vi.attained_R_base = R_base_tracker * row.orientation.toRotationMatrix();
      if (commanded_R_tracker) {
        vi.has_commanded_orientation = true;
        vi.commanded_R_base = R_base_tracker * commanded_R_tracker(p.q_rad);
      }
    }
    v.push_back(vi);
  }
  if (missing) *missing = static_cast<int>(std::count(seen.begin(), seen.end(), false));
  return v;
}

}  // namespace pa10::calib::iso9283
