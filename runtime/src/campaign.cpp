#include "pa10/runtime/campaign.hpp"
#include "pa10/compensator/log.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/runtime/realtime.hpp"
#include "pa10/runtime/trajectory.hpp"


#include "pa10/compensator/rotation.hpp"

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace pa10::runtime {

std::vector<CampaignTarget> campaign_targets(const io::Tool& tool) {
  if (tool.probe && !tool.smr.empty()) {
    throw Error("campaign: a tool with a 6-DoF probe and further reflectors is not supported (measure them in two campaigns)");
  }
  std::vector<CampaignTarget> t{{0, tool.probe}};
  for (int id : tool.smr) t.push_back({id, false});
  return t;
}

namespace {
/// Where to point the beam for each reflector of a tool. The nominal model's prediction alone
/// can be centimetres off (the tracker's place is known only roughly before a calibration), so:
///  - the reflector the beam followed from the last point (at the start: smr 0, by convention)
///    is measured first, without pointing;
///  - the others of the same point are aimed from it: its reading plus the predicted vector
///    between the two nests (a rotation error of the prediction moves that 87 mm vector by
///    millimetres only);
///  - once readings of three points are in (this run's or the resumed file's), a rigid
///    correction of the prediction (Kabsch over every reading) aims any reflector directly.
class Aimer {
 public:
  explicit Aimer(std::function<Vector3d(int, const JointVector&)> predict) : predict_(std::move(predict)) {}
  void add(int point_id, int smr, const JointVector& q, const Vector3d& p) {
    pred_.push_back(predict_(smr, q));
    meas_.push_back(p);
    points_.insert(point_id);
    if (points_.size() >= 3) fit();
  }
  bool registered() const { return registered_; }
  /// The reflector smr at q: from this point's anchor reading when there is one, else by the
  /// registration (or the bare prediction before there is one).
  Vector3d aim(int smr, const JointVector& q, const std::optional<std::pair<int, Vector3d>>& anchor) const {
    if (anchor) return anchor->second + R_ * (predict_(smr, q) - predict_(anchor->first, q));
    return R_ * predict_(smr, q) + t_;
  }

 private:
  void fit() {
    const auto n = static_cast<double>(pred_.size());
    Vector3d a = Vector3d::Zero(), b = Vector3d::Zero();
    for (std::size_t i = 0; i < pred_.size(); ++i) a += pred_[i], b += meas_[i];
    a /= n;
    b /= n;
    Matrix3d M = Matrix3d::Zero();  // sum of (measured - b)(predicted - a)^T: Kabsch
    for (std::size_t i = 0; i < pred_.size(); ++i) M += (meas_[i] - b) * (pred_[i] - a).transpose();
    R_ = nearest_rotation(M);
    t_ = b - R_ * a;
    registered_ = true;
  }
  std::function<Vector3d(int, const JointVector&)> predict_;
  std::vector<Vector3d> pred_, meas_;
  std::set<int> points_;
  bool registered_ = false;
  Matrix3d R_ = Matrix3d::Identity();
  Vector3d t_ = Vector3d::Zero();
};
}  // namespace

CampaignResult run_campaign(const std::vector<CampaignPoint>& points, const std::string& out_csv, bool resume, const ArmLink& link,
                            const CampaignOptions& o, const std::atomic<bool>& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  CampaignResult res;
  // Every point is the arm's (before anything is opened or moved; the session checks the arm's count is the link's).
  for (const auto& pt : points) {
    if (pt.q_rad.size() != link.joints) {
      throw Error("campaign: point " + std::to_string(pt.id) + " has " + std::to_string(pt.q_rad.size()) + " joints, the arm " +
                  std::to_string(link.joints));
    }
  }
  // Declared in this order: on every way out the session's guard holds and switches off the arm
  // first (still at the real-time policy), then the tracker worker is joined, then the file is
  // closed, then the caller's scheduling comes back.
  const std::vector<CampaignTarget> targets = o.targets.empty() ? std::vector<CampaignTarget>{{0, false}} : o.targets;
  const bool aiming = targets.size() > 1;
  if (aiming && !o.aim) throw Error("campaign: several reflectors per point need CampaignOptions::aim");
  io::MeasurementColumns cols;
  cols.uncertainty = true;
  cols.pose_id = cols.t_s = true;
  cols.drift_check = o.drift_check_every > 0;
  for (const auto& t : targets) {
    cols.smr = cols.smr || t.smr != 0;
    cols.orientation = cols.orientation || t.six_dof;
  }
  cols.rot_uncertainty = cols.orientation;
  MeasurementLog log(out_csv, resume, link.joints, cols);
  std::optional<Aimer> aimer;
  if (aiming) {
    aimer.emplace(o.aim);
    for (const auto& row : log.rows()) aimer->add(*row.point_id, row.smr, row.q_rad, row.p_tracker_m);
  }
  int following = 0;  // the reflector the beam is on (-1: not known)
  // When: the acquisition order continues the file's, and the time only moves forward. On the
  // real clock it is Unix time (a break between a run and its resume is real time passing); on
  // simulated time, the file's last time plus this run's simulated time.
  int next_pose = 0;
  double t_last = 0;
  for (const auto& row : log.rows()) {
    next_pose = std::max(next_pose, row.pose_id + 1);
    if (std::isfinite(row.t_s)) t_last = std::max(t_last, row.t_s);
  }
  const auto run_start = link.clock->now();
  auto now_s = [&] {
    if (link.simulated) return t_last + std::chrono::duration<double>(link.clock->now() - run_start).count();
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  };
  TrackerWorker tracker(link.tracker, o.run, &log);  // its thread sets itself SCHED_OTHER
  // Real-time policy (ignore mode): SCHED_FIFO and locked memory when the system allows them.
  const RealtimeScope realtime(o.priority);
  if (!realtime.realtime() && !o.run.quiet && !link.simulated) {
    log::warn("campaign", realtime.why_not() + "; running anyway (real-time policy: ignore)");
  }
  ArmSession session(link);
  session.bring_up();
  struct StreamingFlag {
    std::atomic<bool>* f;
    explicit StreamingFlag(std::atomic<bool>* p) : f(p) {
      if (f) *f = true;
    }
    ~StreamingFlag() {
      if (f) *f = false;
    }
  } streaming_flag(o.streaming);
  const double dt = session.cycle_s();
  drivers::Arm& arm = session.arm();
  // A driver fault ends the campaign: the arm held and switched off first, then ArmFaulted.
  auto faulted = [&] {
    if (o.streaming) *o.streaming = false;
    session.shutdown();
    const auto& st = arm.stats();
    throw ArmFaulted(arm.fault(), "campaign: the arm faulted: " + arm.fault_message() + " (cycles " + std::to_string(st.cycles) +
                                      ", missed " + std::to_string(st.missed) + ", late " + std::to_string(st.late) +
                                      "; worst gap between cycles " +  // (tests/vcan/campaign_resume.sh reads it)
                                      std::to_string(std::chrono::duration<double, std::milli>(st.max_send_gap).count()) + " ms)");
  };
  auto tick = [&](const JointVector& q) {
    if (session.step(q) == drivers::CycleStatus::kFaulted) faulted();
  };
  // Drift checks: the reference posture, measured at the start of a run, after every
  // drift_check_every points and at the end; their point ids are -1, -2, ... (continued from the file).
  int next_check = 0;
  std::map<int, Vector3d> first_check;  // per reflector: the first check's reading
  for (const auto& row : log.rows()) {
    if (!row.drift_check) continue;
    next_check = std::max(next_check, -*row.point_id);
    if (!first_check.count(row.smr)) first_check[row.smr] = row.p_tracker_m;
  }
  // Move to q and settle there; false: stopped or not settled (`settled` says which).
  auto move_to = [&](const JointVector& q, bool& settled) {
    settled = false;
    const JointVector q0 = arm.last_target();
    const double T = quintic_duration(q0, q, o.run.max_velocity_rad_s, o.run.max_acceleration_rad_s2);
    const int n = static_cast<int>(std::ceil(T / dt));
    for (int k = 1; k <= n && !stop; ++k) tick(q0 + quintic(static_cast<double>(k) / n) * (q - q0));
    if (stop) return false;
    // Settle: feedback within settle_rad of the target for settle_cycles cycles.
    int still = 0;
    for (int k = 0; k < static_cast<int>(o.run.settle_timeout_s / dt) && still < o.run.settle_cycles; ++k) {
      tick(q);
      still = (arm.position() - q).cwiseAbs().maxCoeff() < o.run.settle_rad ? still + 1 : 0;
    }
    settled = still >= o.run.settle_cycles;
    return settled;
  };
  // Measure each target of point `id` not in the file yet (and write its row, fsync'ed) while the
  // arm keeps being commanded at q: the controller allows 3 cycles without a command, and a
  // measurement with retries takes far longer.
  auto measure_stop = [&](int id, const JointVector& q_cmd, bool drift) {
    const JointVector qf = arm.position();
    const int pose_id = next_pose++;  // this stop, shared by its reflectors' rows
    auto measure = [&](const CampaignTarget& t, const std::optional<Vector3d>& aim, bool record) -> const StopResult& {
      drivers::MeasureRequest req;
      req.readings = o.run.readings;
      req.max_spread_m = o.run.max_spread_m;
      req.max_retries = o.run.retries;
      req.six_dof = t.six_dof;
      req.aim_m = aim;
      tracker.start(id, t.smr, qf, req, record, pose_id, now_s(), drift);
      if (!session.hold_while_measuring(q_cmd, tracker, o.run.sim_measure_cycles)) faulted();
      const StopResult& r = tracker.result();
      if (aimer) following = r.ok ? t.smr : -1;  // a failed reading may have lost the beam
      return r;
    };
    // The order: the reflector the beam follows first (it needs no pointing), then the rest.
    std::vector<CampaignTarget> order;
    for (const auto& t : targets) {
      if (!log.contains(id, t.smr)) order.insert(aimer && t.smr == following ? order.begin() : order.end(), t);
    }
    std::optional<std::pair<int, Vector3d>> anchor;
    if (aimer && !aimer->registered() && following >= 0 && order.front().smr != following) {
      // The followed reflector is in the file already (a resumed point): read it again as this
      // point's anchor, not written.
      const CampaignTarget f{following, false};
      const StopResult& r = measure(f, std::nullopt, false);
      if (r.ok) anchor = std::make_pair(f.smr, r.m.p_tracker_m);
    }
    for (const auto& t : order) {
      if (stop) break;
      std::optional<Vector3d> aim;
      if (aimer && !(t.smr == following && !anchor)) aim = aimer->aim(t.smr, qf, anchor);
      const StopResult& r = measure(t, aim, true);
      if (!r.ok) {
        if (!o.run.quiet) {
          log::warn("campaign", (drift ? "drift check " + std::to_string(-id) : "point " + std::to_string(id)) +
                                    (aiming ? " reflector " + std::to_string(t.smr) : "") + " not measured: " + r.error);
        }
        ++res.failed;
        continue;
      }
      if (aimer) {
        if (!anchor) anchor = std::make_pair(t.smr, r.m.p_tracker_m);
        aimer->add(id, t.smr, qf, r.m.p_tracker_m);
      }
      io::Measurement row{qf, r.m.p_tracker_m, 0};
      row.smr = t.smr;
      row.has_orientation = r.m.has_orientation;
      row.orientation = r.m.q_tracker_probe;
      row.sigma_m = log.columns().uncertainty ? r.m.std_m : Vector3d::Zero();
      row.sigma_rot_rad = r.m.has_orientation ? r.m.rot_std_rad : 0.0;
      row.pose_id = r.pose_id;
      row.t_s = r.t_s;
      row.drift_check = drift;
      res.rows.push_back(row);
      if (drift) {
        // The drift since the first check of the campaign (this reflector's).
        const auto [it, first] = first_check.emplace(t.smr, r.m.p_tracker_m);
        const double d = first ? 0.0 : (r.m.p_tracker_m - it->second).norm();
        res.max_drift_m = std::max(res.max_drift_m, d);
        if (!o.run.quiet && !first) {
          char b[120];
          std::snprintf(b, sizeof b, "drift check %d: %.4f mm from the first", -id, d * 1e3);
          log::info("campaign", b);
        }
        if (d > o.max_drift_m) res.drift_exceeded = true;
      } else {
        ++res.measured;
      }
    }
  };
  auto drift_check = [&] {
    bool settled = false;
    const int id = -(++next_check);
    if (!move_to(o.drift_reference, settled)) {
      if (!settled && !stop) ++res.failed;
      return;
    }
    measure_stop(id, o.drift_reference, true);
    ++res.drift_checks;
  };
  if (o.drift_check_every > 0 && o.drift_reference.size() != link.joints) {
    throw Error("campaign: the drift checks' reference posture has " + std::to_string(o.drift_reference.size()) + " joints, the arm " +
                std::to_string(link.joints));
  }
  int index = 0, since_check = 0;
  bool checked_start = false;
  for (const auto& pt : points) {
    ++index;
    int todo = 0;
    for (const auto& t : targets) {
      if (log.contains(pt.id, t.smr)) {
        ++res.skipped;
      } else {
        ++todo;
      }
    }
    if (todo == 0) continue;
    if (stop || res.drift_exceeded) {
      res.interrupted = true;
      break;
    }
    if (o.drift_check_every > 0 && (!checked_start || since_check >= o.drift_check_every)) {
      drift_check();
      checked_start = true;
      since_check = 0;
      if (stop || res.drift_exceeded) {
        res.interrupted = true;
        break;
      }
    }
    // Trajectory from the last target to this point, streamed every cycle, then settle.
    bool settled = false;
    if (!move_to(pt.q_rad, settled)) {
      if (stop) {
        res.interrupted = true;
        break;
      }
      res.failed += todo;
      continue;
    }
    measure_stop(pt.id, pt.q_rad, false);
    ++since_check;
    if (stop && std::any_of(targets.begin(), targets.end(), [&](const CampaignTarget& t) { return !log.contains(pt.id, t.smr); })) {
      res.interrupted = true;
      break;
    }
    if (!o.run.quiet) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = el / index * static_cast<double>(points.size() - static_cast<std::size_t>(index));
      log::progress({"campaign", static_cast<double>(index), static_cast<double>(points.size()), "points", "", eta,
                     index == static_cast<int>(points.size())});
    }
  }
  // The closing check: the drift over the last points.
  if (o.drift_check_every > 0 && since_check > 0 && !stop && !res.drift_exceeded) drift_check();
  if (o.streaming) *o.streaming = false;
  session.shutdown();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace pa10::runtime
