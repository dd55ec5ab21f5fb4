#include "pa10/runtime/session.hpp"
#include "pa10/compensator/errors.hpp"

#include "pa10/io/csv.hpp"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

namespace pa10::runtime {

drivers::DriverOptions driver_config(const RobotDescription& robot, int cycle_us) {
  // The PA10 driver speaks the PA10's 7-axis CAN protocol; another arm has no driver yet.
  if (robot.joint_count() != kNumJoints) {
    throw Error(robot.name + " has " + std::to_string(robot.joint_count()) +
                " joints: the arm session drives the PA10's 7 axes over CAN (a driver for another arm is not written yet)");
  }
  drivers::DriverOptions c;
  c.lower_rad = robot.lower_limits();
  c.upper_rad = robot.upper_limits();
  c.set_cycle(std::chrono::microseconds(cycle_us));
  return c;
}

SocketCanLink open_socketcan_link(const RobotDescription& robot, const RunOptions& o) {
  if (o.can == "loopback") throw drivers::CanError("CAN 'loopback' is pa10cal's embedded emulators; give a SocketCAN interface (can0, vcan0, …)");
  SocketCanLink s;
  s.bus = drivers::open_socketcan(o.can);
  s.link.bus = s.bus.get();
  s.link.driver = driver_config(robot, o.cycle_us);
  s.link.tracker = o.tracker;
  return s;
}

// ---------------------------------------------------------------------------------------------

MeasurementLog::MeasurementLog(const std::string& path, bool resume, int joints, LogColumns cols)
    : path_(path), joints_(joints), cols_(cols) {
  const bool exists = std::filesystem::exists(path);
  if (exists && !resume) throw Error(path + ": exists; use --resume to continue it or choose another --out");
  if (exists) {
    const auto t = io::read_csv(path);
    const int c = t.column("point_id");
    (void)io::joints_from(t, joints);  // its joint columns are this arm's (a column beyond them is named)
    // It is continued with the columns it has; those this run needs must be there.
    if (cols.smr && !t.has_column("smr")) throw FileError(path, 1, "smr", "missing: this run measures several reflectors per point");
    if (cols.orientation && !t.has_column("qw")) throw FileError(path, 1, "qw", "missing: this run measures a 6-DoF probe");
    cols_.smr = t.has_column("smr");
    cols_.orientation = t.has_column("qw");
    cols_.uncertainty = t.has_column("ux_mm");
    cols_.time = t.has_column("pose_id") && t.has_column("t_s");
    if (cols.drift_check && !t.has_column("drift_check")) {
      throw FileError(path, 1, "drift_check", "missing: this run takes drift checks (a campaign without them wrote the file)");
    }
    cols_.drift_check = t.has_column("drift_check");
    const int sc = cols_.smr ? t.column("smr") : -1;
    const auto q = io::joints_from(t, joints);
    const auto p = io::positions_from(t);
    const int pc = cols_.time ? t.column("pose_id") : -1, tc = cols_.time ? t.column("t_s") : -1;
    for (std::size_t r = 0; r < t.size(); ++r) {
      Row row{static_cast<int>(t.number(r, c)), sc >= 0 ? static_cast<int>(t.number(r, sc)) : 0, q[r], p[r]};
      if (cols_.time) {
        row.pose_id = static_cast<int>(t.number(r, pc));
        row.t_s = t.number(r, tc);
      }
      if (cols_.drift_check) row.drift_check = t.number(r, t.column("drift_check")) == 1;
      rows_.insert({row.point_id, row.smr});
      list_.push_back(row);
    }
  }
  f_ = std::fopen(path.c_str(), exists ? "a" : "w");
  if (!f_) throw FileError(path, 0, "", "cannot open for writing");
  if (!exists) {
    std::fprintf(f_, "point_id");
    for (const auto& c : io::joint_columns(joints_)) std::fprintf(f_, ",%s", c.c_str());
    for (const auto& c : io::position_columns()) std::fprintf(f_, ",%s", c.c_str());
    if (cols_.smr) std::fprintf(f_, ",smr");
    if (cols_.orientation) std::fprintf(f_, ",qw,qx,qy,qz");
    if (cols_.uncertainty) std::fprintf(f_, ",ux_mm,uy_mm,uz_mm");
    if (cols_.orientation) std::fprintf(f_, ",urot_mrad");
    if (cols_.time) std::fprintf(f_, ",pose_id,t_s");
    if (cols_.drift_check) std::fprintf(f_, ",drift_check");
    std::fprintf(f_, "\n");
    std::fflush(f_);
    ::fsync(::fileno(f_));
  }
}

MeasurementLog::~MeasurementLog() {
  if (f_) std::fclose(f_);
}

void MeasurementLog::append(int point_id, const JointVector& q, const Vector3d& p_m) {
  drivers::TrackerMeasurement m;
  m.p_tracker_m = p_m;
  append(point_id, 0, q, m);
}

void MeasurementLog::append(int point_id, int smr, const JointVector& q, const drivers::TrackerMeasurement& m, int pose_id, double t_s,
                            bool drift_check) {
  if (drift_check && !cols_.drift_check) throw Error(path_ + ": a drift check for a file without a drift_check column");
  if (q.size() != joints_) throw Error(path_ + ": a row of " + std::to_string(q.size()) + " joints for a file of " + std::to_string(joints_));
  if (smr != 0 && !cols_.smr) throw Error(path_ + ": a row of reflector " + std::to_string(smr) + " for a file without an smr column");
  if (m.has_orientation && !cols_.orientation) throw Error(path_ + ": a 6-DoF row for a file without orientation columns");
  std::fprintf(f_, "%d", point_id);
  for (int j = 0; j < joints_; ++j) std::fprintf(f_, ",%.17g", q[j]);
  for (int k = 0; k < 3; ++k) std::fprintf(f_, ",%.17g", m.p_tracker_m[k] * 1e3);
  if (cols_.smr) std::fprintf(f_, ",%d", smr);
  if (cols_.orientation) {
    if (!m.has_orientation) throw Error(path_ + ": a file of 6-DoF rows needs an orientation in every row");
    const auto& o = m.q_tracker_probe;
    std::fprintf(f_, ",%.17g,%.17g,%.17g,%.17g", o.w(), o.x(), o.y(), o.z());
  }
  // 0: the tracker reported none.
  if (cols_.uncertainty) std::fprintf(f_, ",%.17g,%.17g,%.17g", m.std_m[0] * 1e3, m.std_m[1] * 1e3, m.std_m[2] * 1e3);
  if (cols_.orientation) std::fprintf(f_, ",%.17g", m.rot_std_rad * 1e3);
  if (cols_.time) {
    if (pose_id < 0 || !std::isfinite(t_s)) throw Error(path_ + ": a row without its acquisition time for a file with pose_id,t_s");
    std::fprintf(f_, ",%d,%.17g", pose_id, t_s);
  }
  if (cols_.drift_check) std::fprintf(f_, ",%d", drift_check ? 1 : 0);
  std::fprintf(f_, "\n");
  if (std::fflush(f_) != 0 || ::fsync(::fileno(f_)) != 0) throw FileError(path_, 0, "", "write failed (disk full?)");
  rows_.insert({point_id, smr});
  list_.push_back({point_id, smr, q, m.p_tracker_m, pose_id, t_s, drift_check});
}

// ---------------------------------------------------------------------------------------------

namespace {
drivers::TrackerClientOptions tracker_config(const std::string& address) {
  if (address.empty()) throw Error("the run measures: give --tracker (tcp://HOST:PORT or serial:/dev/…)");
  drivers::TrackerClientOptions c;
  c.address = address;
  return c;
}
}  // namespace

TrackerWorker::TrackerWorker(const std::string& address, const RunOptions& o, MeasurementLog* log)
    : client_(tracker_config(address)), o_(o), log_(log) {
  // A tracker that drops the connection while it is being set up (power, network, a fault) is
  // asked again, with the client's back-off, before the run gives up.
  client_.reconnect();
  thread_ = std::thread([this] { serve(); });
}

TrackerWorker::~TrackerWorker() {
  quit_ = true;
  request_.fetch_add(1);
  request_.notify_one();
  thread_.join();
}

void TrackerWorker::start(int point_id, const JointVector& q) noexcept {
  drivers::MeasureRequest req;
  req.readings = o_.readings;
  req.max_spread_m = o_.max_spread_m;
  req.max_retries = o_.retries;
  start(point_id, 0, q, req);
}

void TrackerWorker::start(int point_id, int smr, const JointVector& q, const drivers::MeasureRequest& req, bool record, int pose_id,
                          double t_s, bool drift_check) noexcept {
  req_ = req;
  record_ = record;
  result_.pose_id = pose_id;
  result_.t_s = t_s;
  result_.drift_check = drift_check;
  result_.smr = smr;
  result_.point_id = point_id;
  result_.q_rad = q;
  ++started_;
  request_.store(started_, std::memory_order_release);
  request_.notify_one();
}

void TrackerWorker::serve() {
  // Not real-time: the loop thread that created us may run SCHED_FIFO.
  sched_param sp{};
  (void)::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &sp);
  int served = 0;
  for (;;) {
    request_.wait(served);
    if (quit_) return;
    const int req = request_.load(std::memory_order_acquire);
    StopResult& r = result_;
    r.ok = false;
    r.error.clear();
    try {
      r.m = client_.measure(req_);
      if (log_ && record_) log_->append(r.point_id, r.smr, r.q_rad, r.m, r.pose_id, r.t_s, r.drift_check);
      r.ok = true;
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    {
      std::lock_guard<std::mutex> l(history_m_);
      history_.push_back(r);
    }
    served = req;
    done_.store(req, std::memory_order_release);
    done_.notify_all();
  }
}

std::vector<StopResult> TrackerWorker::history() const {
  std::lock_guard<std::mutex> l(history_m_);
  return history_;
}

// ---------------------------------------------------------------------------------------------

namespace {
std::unique_ptr<drivers::Arm> make_arm(const ArmLink& link) {
  if (link.make_arm) return link.make_arm();
  if (!link.bus) throw Error("ArmSession: no bus and no arm");
  return std::make_unique<drivers::Pa10Arm>(*link.bus, link.driver, *link.clock);
}
}  // namespace

ArmSession::ArmSession(const ArmLink& link) : link_(link), arm_(make_arm(link)), pacer_(*link.clock, link.driver.cycle_period) {
  if (arm_->joints() != link.joints) {
    throw Error("ArmSession: " + arm_->name() + " has " + std::to_string(arm_->joints()) + " joints, the run expects " +
                std::to_string(link.joints));
  }
}

ArmSession::~ArmSession() { shutdown(); }

void ArmSession::bring_up() {
  armed_ = true;  // from the first command on, the arm is ours to switch off
  arm_->bring_up();
  pacer_.restart();
}

drivers::CycleStatus ArmSession::step(const JointVector& q) noexcept {
  const auto s = arm_->cycle(q);
  pacer_.wait();
  return s;
}

bool ArmSession::hold_while_measuring(const JointVector& q, const TrackerWorker& tracker, int sim_measure_cycles) noexcept {
  if (link_.simulated) {
    // Simulated time stands still while the tracker thread measures (nothing of the simulation
    // runs meanwhile: the same seed gives the same run), then the measurement's duration passes
    // with the arm held.
    tracker.wait();
    for (int k = 0; k < sim_measure_cycles; ++k) {
      if (step(q) == drivers::CycleStatus::kFaulted) return false;
    }
    return true;
  }
  while (!tracker.done()) {
    if (step(q) == drivers::CycleStatus::kFaulted) return false;
  }
  return true;
}

void ArmSession::shutdown() noexcept {
  if (!armed_) return;
  armed_ = false;
  arm_->hold_and_shutdown();
}

}  // namespace pa10::runtime
