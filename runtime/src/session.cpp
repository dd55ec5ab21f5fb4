#include "pa10/runtime/session.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/firmware_iface/protocol.hpp"

#include "pa10/compensator/log.hpp"
#include "pa10/io/csv.hpp"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

namespace pa10::runtime {

drivers::DriverOptions driver_config(const RobotDescription& robot, int cycle_us) {
  // The description says which driver moves the arm; the joint count never decides it.
  if (!robot.pa10_can()) {
    throw Error(robot.name + ": its description does not say `driver: pa10-can`, and the PA10's CAN driver is the only "
                "driver here (" + (robot.driver.empty() ? std::string("none given") : "driver: " + robot.driver) +
                "); move it with its own controller, or run the embedded simulated arm (--can loopback)");
  }
  if (robot.joint_count() != fw::kJoints) {
    throw Error(robot.name + " has " + std::to_string(robot.joint_count()) + " joints: `driver: pa10-can` drives the PA10's " +
                std::to_string(fw::kJoints) + " axes");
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
  s.link.joints = robot.joint_count();
  s.link.tracker = o.tracker;
  return s;
}

// ---------------------------------------------------------------------------------------------

MeasurementLog::MeasurementLog(const std::string& path, bool resume, int joints, io::MeasurementColumns cols) : path_(path) {
  cols.point_id = true;
  const bool exists = std::filesystem::exists(path);
  if (exists && !resume) throw Error(path + ": exists; use --resume to continue it or choose another --out");
  if (exists) {
    torn_ = io::drop_torn_last_row(path);
    if (!torn_.empty()) log::warn("measurements", path + ": the last row was cut while it was written; it is removed and measured again");
    const auto t = io::read_csv(path);
    (void)t.column("point_id");
    // It is continued with the columns it has; those this run needs must be there.
    if (cols.smr && !t.has_column("smr")) throw FileError(path, 1, "smr", "missing: this run measures several reflectors per point");
    if (cols.orientation && !t.has_column("qw")) throw FileError(path, 1, "qw", "missing: this run measures a 6-DoF probe");
    if (cols.drift_check && !t.has_column("drift_check")) {
      throw FileError(path, 1, "drift_check", "missing: this run takes drift checks (a campaign without them wrote the file)");
    }
    cols = io::measurement_columns_of(t);
    list_ = io::measurements_from(t, joints);  // its joint columns are this arm's (a column beyond them is named)
    // Rows are appended in the writer's column order: a file in another order, or with columns
    // the writer does not know, would get misaligned rows.
    if (t.columns != io::measurement_header(joints, cols)) {
      std::string have;
      for (const auto& c : t.columns) have += (have.empty() ? "" : ",") + c;
      throw FileError(path, 1, "", "cannot be continued: its columns (" + have + ") are not those a campaign of this arm writes");
    }
    for (const auto& row : list_) rows_.insert({*row.point_id, row.smr});
  }
  writer_ = std::make_unique<io::MeasurementWriter>(path, joints, cols, exists);
  writer_->sync();
}

void MeasurementLog::append(int point_id, const JointVector& q, const Vector3d& p_m) {
  drivers::TrackerMeasurement m;
  m.p_tracker_m = p_m;
  append(point_id, 0, q, m);
}

void MeasurementLog::append(int point_id, int smr, const JointVector& q, const drivers::TrackerMeasurement& m, int pose_id, double t_s,
                            bool drift_check) {
  io::Measurement row{q, m.p_tracker_m, 0};
  row.point_id = point_id;
  row.smr = smr;
  row.has_orientation = m.has_orientation;
  row.orientation = m.q_tracker_probe;
  row.sigma_m = m.std_m;  // 0: the tracker reported none
  row.sigma_rot_rad = m.has_orientation ? m.rot_std_rad : 0.0;
  row.pose_id = pose_id;
  row.t_s = t_s;
  row.drift_check = drift_check;
  writer_->write(row);
  writer_->sync();
  rows_.insert({point_id, smr});
  list_.push_back(row);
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
