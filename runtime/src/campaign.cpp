#include "pa10/runtime/campaign.hpp"
#include "pa10/compensator/log.hpp"

#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/ik.hpp"
#include "pa10/io/csv.hpp"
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

std::vector<CampaignPoint> points_from_targets(const RobotDescription& robot, const std::vector<Vector3d>& targets) {
  const KinematicModel nominal = robot.nominal_model();
  const JointLimits lim{robot.lower_limits(), robot.upper_limits()};
  std::vector<CampaignPoint> pts;
  int id = 0;
  for (const auto& t : targets) {
    const auto ik = solve_position_ik(nominal, lim, t, robot.reference_posture_rad, robot.reference_posture_rad);
    if (ik.status != IkStatus::kConverged) throw Error("campaign: target " + std::to_string(id) + " unreachable by the nominal IK");
    pts.push_back({id++, ik.q_rad});
  }
  return pts;
}

std::vector<CampaignPoint> points_from_joints(const RobotDescription& robot, const io::CsvTable& t) {
  const auto q = io::joints_from(t, robot);
  const JointVector lo = robot.lower_limits(), hi = robot.upper_limits();
  std::vector<CampaignPoint> pts;
  for (std::size_t i = 0; i < q.size(); ++i) {
    for (int j = 0; j < robot.joint_count(); ++j) {
      if (q[i][j] < lo[j] || q[i][j] > hi[j]) {
        throw FileError(t.origin, t.lines[i], "q" + std::to_string(j + 1) + "_rad",
                        "outside the joint limits [" + std::to_string(lo[j]) + ", " + std::to_string(hi[j]) + "] of " + robot.name);
      }
    }
    pts.push_back({static_cast<int>(i), q[i]});
  }
  return pts;
}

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

namespace {
/// The columns a campaign writes: its targets' (smr, orientation), the uncertainty, the time.
io::MeasurementColumns campaign_columns(const std::vector<CampaignTarget>& targets, const CampaignOptions& o) {
  io::MeasurementColumns cols;
  cols.uncertainty = true;
  cols.pose_id = cols.t_s = true;
  cols.drift_check = o.drift_check_every > 0;
  for (const auto& t : targets) {
    cols.smr = cols.smr || t.smr != 0;
    cols.orientation = cols.orientation || t.six_dof;
  }
  cols.rot_uncertainty = cols.orientation;
  return cols;
}

/// Sets a flag for as long as it lives (CampaignOptions::streaming).
struct StreamingFlag {
  std::atomic<bool>* f;
  explicit StreamingFlag(std::atomic<bool>* p) : f(p) {
    if (f) *f = true;
  }
  ~StreamingFlag() {
    if (f) *f = false;
  }
  StreamingFlag(const StreamingFlag&) = delete;
  StreamingFlag& operator=(const StreamingFlag&) = delete;
};

/// One run of a campaign over the arm behind a link. The members are declared in this order: on
/// every way out the session's guard holds and switches off the arm first (still at the
/// real-time policy), then the tracker worker is joined, then the file is closed, then the
/// caller's scheduling comes back.
class CampaignRun {
 public:
  CampaignRun(const std::string& out_csv, bool resume, const ArmLink& link, const CampaignOptions& o, const std::atomic<bool>& stop)
      : o_(o),
        link_(link),
        stop_(stop),
        targets_(o.targets.empty() ? std::vector<CampaignTarget>{{0, false}} : o.targets),
        aiming_(targets_.size() > 1),
        log_(out_csv, resume, link.joints, (check_aim(), campaign_columns(targets_, o))),
        run_start_(link.clock->now()),
        tracker_(link.tracker, o.run, &log_),  // its thread sets itself SCHED_OTHER
        realtime_(o.priority),                 // ignore mode: SCHED_FIFO and locked memory when the system allows them
        session_(link) {
    if (aiming_) {
      aimer_.emplace(o.aim);
      for (const auto& row : log_.rows()) aimer_->add(*row.point_id, row.smr, row.q_rad, row.p_tracker_m);
    }
    // When: the acquisition order continues the file's, and the time only moves forward. On the
    // real clock it is Unix time (a break between a run and its resume is real time passing); on
    // simulated time, the file's last time plus this run's simulated time.
    for (const auto& row : log_.rows()) {
      next_pose_ = std::max(next_pose_, row.pose_id + 1);
      if (std::isfinite(row.t_s)) t_last_ = std::max(t_last_, row.t_s);
    }
    if (!realtime_.realtime() && !o.run.quiet && !link.simulated) {
      log::warn("campaign", realtime_.why_not() + "; running anyway (real-time policy: ignore)");
    }
    session_.bring_up();
    streaming_.emplace(o.streaming);
    dt_ = session_.cycle_s();
    // Drift checks: the reference posture, measured at the start of a run, after every
    // drift_check_every points and at the end; their point ids are -1, -2, ... (continued from the file).
    for (const auto& row : log_.rows()) {
      if (!row.drift_check) continue;
      next_check_ = std::max(next_check_, -*row.point_id);
      if (!first_check_.count(row.smr)) first_check_[row.smr] = row.p_tracker_m;
    }
  }

  CampaignResult run(const std::vector<CampaignPoint>& points, std::chrono::steady_clock::time_point t0);

 private:
  void check_aim() const {
    if (aiming_ && !o_.aim) throw Error("campaign: several reflectors per point need CampaignOptions::aim");
  }
  double now_s() const {
    if (link_.simulated) return t_last_ + std::chrono::duration<double>(link_.clock->now() - run_start_).count();
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  }
  drivers::Arm& arm() { return session_.arm(); }
  /// A driver fault ends the campaign: the arm held and switched off first, then ArmFaulted.
  [[noreturn]] void faulted() {
    if (o_.streaming) *o_.streaming = false;
    session_.shutdown();
    const auto& st = arm().stats();
    throw ArmFaulted(arm().fault(), "campaign: the arm faulted: " + arm().fault_message() + " (cycles " + std::to_string(st.cycles) +
                                        ", missed " + std::to_string(st.missed) + ", late " + std::to_string(st.late) +
                                        "; worst gap between cycles " +  // (tests/vcan/campaign_resume.sh reads it)
                                        std::to_string(std::chrono::duration<double, std::milli>(st.max_send_gap).count()) + " ms)");
  }
  void tick(const JointVector& q) {
    if (session_.step(q) == drivers::CycleStatus::kFaulted) faulted();
  }
  bool move_to(const JointVector& q, bool& settled);
  const StopResult& measure(int id, const CampaignTarget& t, const JointVector& qf, const JointVector& q_cmd, const std::optional<Vector3d>& aim,
                            bool record, int pose_id, bool drift);
  void measure_stop(int id, const JointVector& q_cmd, bool drift);
  void record(int id, const CampaignTarget& t, const JointVector& qf, const StopResult& r, bool drift);
  void drift_check();
  /// Readings of point `pt` still to take (the others counted as skipped).
  int still_to_measure(const CampaignPoint& pt);

  const CampaignOptions& o_;
  const ArmLink& link_;
  const std::atomic<bool>& stop_;
  const std::vector<CampaignTarget> targets_;
  const bool aiming_;
  MeasurementLog log_;
  std::optional<Aimer> aimer_;
  int following_ = 0;  // the reflector the beam is on (-1: not known)
  int next_pose_ = 0;
  double t_last_ = 0;
  const std::chrono::nanoseconds run_start_;
  TrackerWorker tracker_;
  const RealtimeScope realtime_;
  ArmSession session_;
  std::optional<StreamingFlag> streaming_;
  double dt_ = 0;
  int next_check_ = 0;
  std::map<int, Vector3d> first_check_;  // per reflector: the first check's reading
  CampaignResult res_;
};

// Move to q and settle there; false: stopped or not settled (`settled` says which).
bool CampaignRun::move_to(const JointVector& q, bool& settled) {
  settled = false;
  const JointVector q0 = arm().last_target();
  const double T = quintic_duration(q0, q, o_.run.max_velocity_rad_s, o_.run.max_acceleration_rad_s2);
  const int n = static_cast<int>(std::ceil(T / dt_));
  for (int k = 1; k <= n && !stop_; ++k) tick(q0 + quintic(static_cast<double>(k) / n) * (q - q0));
  if (stop_) return false;
  // Settle: feedback within settle_rad of the target for settle_cycles cycles.
  int still = 0;
  for (int k = 0; k < static_cast<int>(o_.run.settle_timeout_s / dt_) && still < o_.run.settle_cycles; ++k) {
    tick(q);
    still = (arm().position() - q).cwiseAbs().maxCoeff() < o_.run.settle_rad ? still + 1 : 0;
  }
  settled = still >= o_.run.settle_cycles;
  return settled;
}

// One reading of target t at the stop (the arm kept commanded at q_cmd).
const StopResult& CampaignRun::measure(int id, const CampaignTarget& t, const JointVector& qf, const JointVector& q_cmd,
                                       const std::optional<Vector3d>& aim, bool record, int pose_id, bool drift) {
  drivers::MeasureRequest req;
  req.readings = o_.run.readings;
  req.max_spread_m = o_.run.max_spread_m;
  req.max_retries = o_.run.retries;
  req.six_dof = t.six_dof;
  req.aim_m = aim;
  tracker_.start(id, t.smr, qf, req, record, pose_id, now_s(), drift);
  if (!session_.hold_while_measuring(q_cmd, tracker_, o_.run.sim_measure_cycles)) faulted();
  const StopResult& r = tracker_.result();
  if (aimer_) following_ = r.ok ? t.smr : -1;  // a failed reading may have lost the beam
  return r;
}

// Measure each target of point `id` not in the file yet (and write its row, fsync'ed) while the
// arm keeps being commanded at q: the controller allows 3 cycles without a command, and a
// measurement with retries takes far longer.
void CampaignRun::measure_stop(int id, const JointVector& q_cmd, bool drift) {
  const JointVector qf = arm().position();
  const int pose_id = next_pose_++;  // this stop, shared by its reflectors' rows
  // The order: the reflector the beam follows first (it needs no pointing), then the rest.
  std::vector<CampaignTarget> order;
  for (const auto& t : targets_) {
    if (!log_.contains(id, t.smr)) order.insert(aimer_ && t.smr == following_ ? order.begin() : order.end(), t);
  }
  std::optional<std::pair<int, Vector3d>> anchor;
  if (aimer_ && !aimer_->registered() && following_ >= 0 && order.front().smr != following_) {
    // The followed reflector is in the file already (a resumed point): read it again as this
    // point's anchor, not written.
    const CampaignTarget f{following_, false};
    const StopResult& r = measure(id, f, qf, q_cmd, std::nullopt, false, pose_id, drift);
    if (r.ok) anchor = std::make_pair(f.smr, r.m.p_tracker_m);
  }
  for (const auto& t : order) {
    if (stop_) break;
    std::optional<Vector3d> aim;
    if (aimer_ && !(t.smr == following_ && !anchor)) aim = aimer_->aim(t.smr, qf, anchor);
    const StopResult& r = measure(id, t, qf, q_cmd, aim, true, pose_id, drift);
    if (!r.ok) {
      if (!o_.run.quiet) {
        log::warn("campaign", (drift ? "drift check " + std::to_string(-id) : "point " + std::to_string(id)) +
                                  (aiming_ ? " reflector " + std::to_string(t.smr) : "") + " not measured: " + r.error);
      }
      ++res_.failed;
      continue;
    }
    if (aimer_) {
      if (!anchor) anchor = std::make_pair(t.smr, r.m.p_tracker_m);
      aimer_->add(id, t.smr, qf, r.m.p_tracker_m);
    }
    record(id, t, qf, r, drift);
  }
}

// A reading taken (its row is in the file): into the result, and a drift check compared with the first.
void CampaignRun::record(int id, const CampaignTarget& t, const JointVector& qf, const StopResult& r, bool drift) {
  io::Measurement row{qf, r.m.p_tracker_m, 0};
  row.smr = t.smr;
  row.has_orientation = r.m.has_orientation;
  row.orientation = r.m.q_tracker_probe;
  row.sigma_m = log_.columns().uncertainty ? r.m.std_m : Vector3d::Zero();
  row.sigma_rot_rad = r.m.has_orientation ? r.m.rot_std_rad : 0.0;
  row.pose_id = r.pose_id;
  row.t_s = r.t_s;
  row.drift_check = drift;
  res_.rows.push_back(row);
  if (!drift) {
    ++res_.measured;
    return;
  }
  // The drift since the first check of the campaign (this reflector's).
  const auto [it, first] = first_check_.emplace(t.smr, r.m.p_tracker_m);
  const double d = first ? 0.0 : (r.m.p_tracker_m - it->second).norm();
  res_.max_drift_m = std::max(res_.max_drift_m, d);
  if (!o_.run.quiet && !first) {
    char b[120];
    std::snprintf(b, sizeof b, "drift check %d: %.4f mm from the first", -id, d * 1e3);
    log::info("campaign", b);
  }
  if (d > o_.max_drift_m) res_.drift_exceeded = true;
}

void CampaignRun::drift_check() {
  bool settled = false;
  const int id = -(++next_check_);
  if (!move_to(o_.drift_reference, settled)) {
    if (!settled && !stop_) ++res_.failed;
    return;
  }
  measure_stop(id, o_.drift_reference, true);
  ++res_.drift_checks;
}

int CampaignRun::still_to_measure(const CampaignPoint& pt) {
  int todo = 0;
  for (const auto& t : targets_) {
    if (log_.contains(pt.id, t.smr)) {
      ++res_.skipped;
    } else {
      ++todo;
    }
  }
  return todo;
}

CampaignResult CampaignRun::run(const std::vector<CampaignPoint>& points, std::chrono::steady_clock::time_point t0) {
  if (o_.drift_check_every > 0 && o_.drift_reference.size() != link_.joints) {
    throw Error("campaign: the drift checks' reference posture has " + std::to_string(o_.drift_reference.size()) + " joints, the arm " +
                std::to_string(link_.joints));
  }
  int index = 0, since_check = 0;
  bool checked_start = false;
  for (const auto& pt : points) {
    ++index;
    const int todo = still_to_measure(pt);
    if (todo == 0) continue;
    if (stop_ || res_.drift_exceeded) {
      res_.interrupted = true;
      break;
    }
    if (o_.drift_check_every > 0 && (!checked_start || since_check >= o_.drift_check_every)) {
      drift_check();
      checked_start = true;
      since_check = 0;
      if (stop_ || res_.drift_exceeded) {
        res_.interrupted = true;
        break;
      }
    }
    // Trajectory from the last target to this point, streamed every cycle, then settle.
    bool settled = false;
    if (!move_to(pt.q_rad, settled)) {
      if (stop_) {
        res_.interrupted = true;
        break;
      }
      res_.failed += todo;
      continue;
    }
    measure_stop(pt.id, pt.q_rad, false);
    ++since_check;
    if (stop_ && std::any_of(targets_.begin(), targets_.end(), [&](const CampaignTarget& t) { return !log_.contains(pt.id, t.smr); })) {
      res_.interrupted = true;
      break;
    }
    if (!o_.run.quiet) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = el / index * static_cast<double>(points.size() - static_cast<std::size_t>(index));
      log::progress({"campaign", static_cast<double>(index), static_cast<double>(points.size()), "points", "", eta,
                     index == static_cast<int>(points.size())});
    }
  }
  // The closing check: the drift over the last points.
  if (o_.drift_check_every > 0 && since_check > 0 && !stop_ && !res_.drift_exceeded) drift_check();
  if (o_.streaming) *o_.streaming = false;
  session_.shutdown();
  res_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res_;
}
}  // namespace

CampaignResult run_campaign(const std::vector<CampaignPoint>& points, const std::string& out_csv, bool resume, const ArmLink& link,
                            const CampaignOptions& o, const std::atomic<bool>& stop) {
  const auto t0 = std::chrono::steady_clock::now();
  // Every point is the arm's (before anything is opened or moved; the session checks the arm's count is the link's).
  for (const auto& pt : points) {
    if (pt.q_rad.size() != link.joints) {
      throw Error("campaign: point " + std::to_string(pt.id) + " has " + std::to_string(pt.q_rad.size()) + " joints, the arm " +
                  std::to_string(link.joints));
    }
  }
  CampaignRun run(out_csv, resume, link, o, stop);
  return run.run(points, t0);
}

}  // namespace pa10::runtime
