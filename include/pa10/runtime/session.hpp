#pragma once
/// @file session.hpp
/// The runtime that moves the arm: one session for every program that does (the real-time
/// loop `pa10rt` / `pa10cal run`, the measurement campaign, the soak). It owns the arm
/// (drivers::Arm: the PA10 driver on CAN, or the embedded simulated arm of any description),
/// the cycle pacer, the tracker worker and the measurement file, and guarantees one thing on
/// every exit path: once the arm was brought up, it ends held and switched off (quick stop,
/// then disable voltage, then NMT stop), whether the algorithm returns, the driver faults, an
/// exception unwinds the stack or a signal asks the program to stop (the signal handler only
/// sets the stop flag the algorithms poll; the session does the rest).
///
/// Seams, as libfranka's ControlLoop over an abstract RobotControl: the bus (drivers::CanBus),
/// the clock that times and paces the cycle (drivers::Clock) and the tracker's address come in
/// an ArmLink chosen by the program's main: SocketCAN and the monotonic clock for the arm, or
/// (pa10cal only) the embedded emulators on simulated time. The runtime itself links no
/// emulator and no digital twin.
#include "pa10/compensator/robot.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/clock.hpp"
#include "pa10/drivers/pa10_driver.hpp"
#include "pa10/drivers/tracker_client.hpp"
#include "pa10/io/csv.hpp"

#include <atomic>
#include <functional>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace pa10::runtime {

/// The options every run that moves the arm shares (campaign, real-time loop, soak).
struct RunOptions {
  std::string can = "loopback";  ///< "loopback" (pa10cal's embedded emulators) or a SocketCAN interface
  std::string tracker;           ///< "tcp://HOST:PORT" / "serial:/dev/…"; empty with loopback: embedded
  /// Joint-space moves (campaign points, the approach of a program).
  double max_velocity_rad_s = 1.0, max_acceleration_rad_s2 = 5.0;
  double settle_rad = 2e-5;  ///< |feedback - target| per joint to count as settled
  int settle_cycles = 10;    ///< ... for this many cycles in a row
  double settle_timeout_s = 4.0;
  int readings = 3;          ///< tracker readings averaged per point
  double max_spread_m = 50e-6;
  int retries = 3;
  /// Bus cycle (2000 us on the PA10; longer only for slow test kernels such as user-mode Linux).
  int cycle_us = fw::kCycleUs;
  /// On simulated time (ArmLink::simulated): simulated time stands still while the tracker
  /// thread measures, then the measurement's duration, this many cycles, passes with the arm
  /// held. Nothing of the simulation runs while the tracker works, so a simulated run is the same
  /// for the same seed whatever the machine's speed. On the real clock the arm is commanded every
  /// cycle until the measurement is done, however long it takes.
  int sim_measure_cycles = 25;
  bool quiet = false;
};

/// What a run talks to, picked by the program's main.
struct ArmLink {
  /// The PA10 on CAN (the production path): a drivers::Pa10Arm on this bus with `driver`'s
  /// settings, made afresh for every session.
  drivers::CanBus* bus = nullptr;
  drivers::Clock* clock = &drivers::monotonic_clock();
  /// The driver's settings; its cycle_period is the bus cycle of every arm (the pacer's period).
  drivers::DriverOptions driver;
  /// Another arm (the embedded simulated arm of any description): when set, every session moves
  /// the arm this makes (on the link's clock) instead of a PA10 on `bus`.
  std::function<std::unique_ptr<drivers::Arm>()> make_arm;
  int joints = 0;  ///< the arm's joint count (the measurement file's columns), set by whoever makes the link
  std::string tracker;  ///< address; empty: no tracker
  bool simulated = false;  ///< simulated time (the embedded default): no real-time policy applies
};

/// The driver settings of a run on `robot`: its joint limits, the bus cycle `cycle_us`.
drivers::DriverOptions driver_config(const RobotDescription& robot, int cycle_us);

/// A SocketCAN link for the arm (the production path): bus on `o.can`, monotonic clock.
struct SocketCanLink {
  std::unique_ptr<drivers::CanBus> bus;
  ArmLink link;
};
SocketCanLink open_socketcan_link(const RobotDescription& robot, const RunOptions& o);

/// The measurement file of a run (columns point_id, q1_rad..qN_rad, x_mm, y_mm, z_mm and the
/// optional ones of io::MeasurementColumns), read and written by the io layer's one codec:
/// appended one fsync'ed row at a time, so that a run stopped at any point loses nothing it
/// measured. A row is one reading of one reflector at one point: (point_id, smr) is unique in
/// the file.
class MeasurementLog {
 public:
  /// Create `path` for an arm of `joints` joints with the columns `cols` (point_id always), or
  /// with `resume` continue it: a last row cut by a crash is removed (that point is measured
  /// again), the rows already in it are read and checked by the codec; its joint columns must be
  /// the arm's, and it must have the columns `cols.smr` / `cols.orientation` /
  /// `cols.drift_check` ask for; it is continued with the columns it has. An existing file
  /// without `resume` is an error, as is an unreadable one.
  MeasurementLog(const std::string& path, bool resume, int joints, io::MeasurementColumns cols);
  MeasurementLog(const MeasurementLog&) = delete;
  MeasurementLog& operator=(const MeasurementLog&) = delete;
  bool contains(int point_id, int smr = 0) const { return rows_.count({point_id, smr}) > 0; }
  /// Append and fsync one row (joints in rad, position in the tracker frame in m, written in mm).
  void append(int point_id, const JointVector& q_rad, const Vector3d& p_m);
  /// The same for reflector `smr`, with what the tracker reported (its uncertainty and, for a
  /// 6-DoF measurement, the orientation).
  void append(int point_id, int smr, const JointVector& q_rad, const drivers::TrackerMeasurement& m, int pose_id = -1,
              double t_s = std::numeric_limits<double>::quiet_NaN(), bool drift_check = false);
  const std::string& path() const { return path_; }
  const io::MeasurementColumns& columns() const { return writer_->columns(); }
  /// Every row in the file (read at resume, then appended), in file order; point_id is set in each.
  const std::vector<io::Measurement>& rows() const { return list_; }
  /// What a resume removed of a row cut at the file's end (empty: nothing).
  const std::string& dropped_torn_row() const { return torn_; }

 private:
  std::string path_;
  std::string torn_;
  std::set<std::pair<int, int>> rows_;  ///< (point_id, smr)
  std::vector<io::Measurement> list_;
  std::unique_ptr<io::MeasurementWriter> writer_;
};

/// One stop's measurement, as the tracker worker left it.
struct StopResult {
  bool ok = false;
  int point_id = -1;
  int smr = 0;          ///< the reflector measured
  int pose_id = -1;     ///< when (the campaign's acquisition order and clock; -1 / NaN: none)
  double t_s = std::numeric_limits<double>::quiet_NaN();
  bool drift_check = false;  ///< a reading of the reference posture
  JointVector q_rad;  ///< the arm's report when the measurement began
  drivers::TrackerMeasurement m;
  std::string error;  ///< why not ok
};

/// The tracker on a thread of its own (not real-time): the loop starts a stop's measurement and
/// keeps commanding the arm every cycle while the worker measures, writes the row to the
/// measurement log (when there is one) and reports done. Nothing the loop calls blocks or
/// allocates. The destructor joins the thread on every path.
class TrackerWorker {
 public:
  /// Connects (with the client's back-off); throws TrackerError when it cannot.
  TrackerWorker(const std::string& address, const RunOptions& o, MeasurementLog* log);
  ~TrackerWorker();
  TrackerWorker(const TrackerWorker&) = delete;
  TrackerWorker& operator=(const TrackerWorker&) = delete;
  /// Start measuring (loop thread; the previous measurement must be done).
  void start(int point_id, const JointVector& q_rad) noexcept;
  /// The same for reflector `smr`, as `req` asks (its readings, spread and retries are the run's
  /// when it leaves them at their defaults; see RunOptions).
  /// With `record` false the reading is not written to the log (an anchor for aiming).
  /// `pose_id` and `t_s` go into the row (LogColumns::time).
  void start(int point_id, int smr, const JointVector& q_rad, const drivers::MeasureRequest& req, bool record = true, int pose_id = -1,
             double t_s = std::numeric_limits<double>::quiet_NaN(), bool drift_check = false) noexcept;
  /// The measurement started last is finished (result() is valid).
  bool done() const noexcept { return done_.load(std::memory_order_acquire) == started_; }
  /// Block until done() (off the cycle: simulated time standing still, or after the hold).
  void wait() const noexcept {
    for (int d = done_.load(std::memory_order_acquire); d != started_; d = done_.load(std::memory_order_acquire)) done_.wait(d);
  }
  const StopResult& result() const { return result_; }
  /// Every measurement's result so far, in order (read it after the loop: it copies).
  std::vector<StopResult> history() const;

 private:
  void serve();
  drivers::TrackerClient client_;
  RunOptions o_;
  MeasurementLog* log_;
  StopResult result_;
  drivers::MeasureRequest req_;
  bool record_ = true;
  mutable std::mutex history_m_;
  std::vector<StopResult> history_;
  int started_ = 0;
  std::atomic<int> request_{0}, done_{0};
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

/// The session: the arm + pacer on the link, the guard that holds and switches off the arm.
class ArmSession {
 public:
  explicit ArmSession(const ArmLink& link);
  /// shutdown(): every exit path ends with the arm held and switched off.
  ~ArmSession();
  ArmSession(const ArmSession&) = delete;
  ArmSession& operator=(const ArmSession&) = delete;

  /// Switch the arm on (the PA10: CiA 402 to operation enabled). Throws (CanError for the PA10);
  /// from the first command on, the guard is armed.
  void bring_up();
  /// One bus cycle with target `q`, then wait for the next cycle's deadline. Never throws;
  /// kFaulted: the arm holds (quick stop), the algorithm should end.
  drivers::CycleStatus step(const JointVector& q) noexcept;
  /// Hold (quick stop), servo off (the PA10: and NMT stop); once (later calls do nothing). Never
  /// throws: a bus that has gone leaves the arm to the controller's watchdog brake.
  void shutdown() noexcept;
  /// The arm has been commanded and not yet shut down.
  bool armed() const { return armed_; }
  /// Keep commanding `q` every cycle while `tracker` finishes the measurement started last
  /// (see RunOptions::sim_measure_cycles for simulated time). false: the arm faulted.
  bool hold_while_measuring(const JointVector& q, const TrackerWorker& tracker, int sim_measure_cycles) noexcept;

  drivers::Arm& arm() { return *arm_; }
  const drivers::Arm& arm() const { return *arm_; }
  drivers::Pacer& pacer() { return pacer_; }
  drivers::Clock& clock() { return *link_.clock; }
  double cycle_s() const { return std::chrono::duration<double>(link_.driver.cycle_period).count(); }
  const ArmLink& link() const { return link_; }

 private:
  ArmLink link_;
  std::unique_ptr<drivers::Arm> arm_;
  drivers::Pacer pacer_;
  bool armed_ = false;
};

}  // namespace pa10::runtime
