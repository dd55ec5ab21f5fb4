#pragma once
/// @file pa10_driver.hpp
/// The PA10 driver: brings the servo controller through its CiA 402 states, streams joint
/// targets every cycle (the driver is the SYNC producer), decodes feedback, counts missed
/// cycles, and faults safely when feedback stops, is late or malformed. It never sends a target
/// outside the joint limits or beyond the per-cycle step bound (docs/can-protocol.md).
#include "pa10/compensator/parameters.hpp"
#include "pa10/drivers/arm.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/clock.hpp"

#include <algorithm>
#include <chrono>
#include <string>
#include <string_view>

namespace pa10 {
/// The PA10-7C's joint count (its servo controller's protocol, fw::kJoints: 7 axes) and a vector
/// of its joints: the sizes of the PA10 driver, its emulator and their tests. Everything else
/// takes its size from the robot description (JointVector).
inline constexpr int kNumJoints = fw::kJoints;
using Vector7d = Eigen::Matrix<double, kNumJoints, 1>;
}  // namespace pa10

namespace pa10::drivers {

struct DriverOptions {
  Vector7d lower_rad = Vector7d::Constant(-3.0);
  Vector7d upper_rad = Vector7d::Constant(3.0);
  double max_step_rad = 0.01;  ///< per 2 ms cycle and joint (5 rad/s)
  /// How long after its SYNC the driver waits for the answer before the next cycle goes out
  /// (the cycle call blocks at most this long; the rest of the 2 ms is the caller's).
  std::chrono::microseconds feedback_timeout{1500};
  /// The bus cycle (2 ms on the PA10; longer only for the user-mode Linux tests). Used by the
  /// driver's own bring-up and shutdown sequences; the caller paces cycle().
  std::chrono::microseconds cycle_period{fw::kCycleUs};
  /// Another bus cycle: the feedback window stays 3/4 of it, and the step bound stays the same
  /// joint speed (0.01 rad per 2 ms = 5 rad/s).
  void set_cycle(std::chrono::microseconds period) {
    max_step_rad = max_step_rad * static_cast<double>(period.count()) / static_cast<double>(cycle_period.count());
    cycle_period = period;
    feedback_timeout = period * 3 / 4;
  }
  int max_missed = fw::kWatchdogCycles;        ///< consecutive cycles without an answer in time -> fault
  int max_feedback_age = fw::kWatchdogCycles;  ///< feedback answering a SYNC this many cycles old -> late-feedback fault
  /// hold_and_shutdown(): quick stop for this long, then disable voltage for `disable_cycles`.
  std::chrono::microseconds quick_stop_hold{20000};
  int disable_cycles = 3;
  /// Reported positions beyond the joint limits by more than this are no real arm's position.
  double position_margin_rad = 0.05;
  /// Cycles of quick_stop_hold at this cycle (at least one).
  int quick_stop_cycles() const {
    return static_cast<int>(std::max<long>(1, (quick_stop_hold.count() + cycle_period.count() - 1) / cycle_period.count()));
  }
};

/// Everything known about the first fault, kept as numbers (the cycle never builds text);
/// describe() makes the message, outside the loop.
struct FaultDetail {
  DriverFault fault = DriverFault::kNone;
  long cycle = 0;                 ///< the driver's cycle count when it was found
  std::uint32_t frame_id = 0;     ///< wrong-dlc, unknown-id
  int dlc = 0, expected_dlc = 0;  ///< wrong-dlc
  int joint = 0;                  ///< out-of-range, EMCY: 1..7 (0: none)
  double value = 0;               ///< out-of-range: the reported position, rad
  int sequence = 0, last_sync = 0;  ///< sequence-gap, late-feedback: answered SYNC, last sent SYNC
  int cycles = 0;                 ///< feedback-timeout, late-feedback: cycles in a row
  fw::ErrorCode emcy = fw::ErrorCode::kNone;  ///< controller-fault by EMCY
  std::uint16_t statusword = 0;   ///< out-of-range statusword, controller-fault by statusword
  int error = 0;                  ///< send-failed, receive-failed: errno
  fw::State state = fw::State::kNotReadyToSwitchOn;  ///< bring-up-failed: where it got stuck
};
/// "late-feedback: 3 cycles without an answer in time (answers came late)", … (allocates).
std::string describe(const FaultDetail& d, const std::string& bus_name);

struct Feedback {
  Vector7d q_rad = Vector7d::Zero();
  std::uint16_t statusword = 0;
  fw::State state = fw::State::kNotReadyToSwitchOn;
  std::uint8_t sequence = 0;
  std::chrono::nanoseconds stamp{0};
};


class Pa10Driver {
 public:
  /// `clock` times the feedback window and paces bring-up and shutdown (the caller paces cycle()).
  Pa10Driver(CanBus& bus, const DriverOptions& cfg, Clock& clock = monotonic_clock());
  /// NMT start, then shutdown -> switch on -> enable operation, one command per cycle, holding
  /// the actual position. Throws CanError naming the state it got stuck in.
  void bring_up(std::chrono::milliseconds timeout = std::chrono::milliseconds(2000));
  /// One cycle: read the feedback that came since the last cycle (waiting at most until
  /// feedback_timeout after the last SYNC), then SYNC + targets (or hold). Never throws, never
  /// allocates, never sleeps beyond the feedback window: a failing bus is a fault (send-failed,
  /// receive-failed) like any other, and the cycle returns kFaulted.
  CycleStatus cycle(const Vector7d& target_rad) noexcept;
  /// Hold (quick stop at the last position for quick_stop_hold), then disable voltage (servo
  /// off, brakes on), then NMT stop, paced by the driver's clock. Never throws: on a dead bus
  /// the frames are lost and the controller's watchdog brakes.
  void hold_and_shutdown() noexcept;
  /// Send a controlword without a new target (hold): for state changes and the e-stop.
  CycleStatus command(std::uint16_t controlword) noexcept;

  DriverFault fault() const { return detail_.fault; }
  const FaultDetail& fault_detail() const { return detail_; }
  /// The first fault as text (allocates: call it outside the loop).
  std::string fault_message() const { return describe(detail_, bus_name_); }
  const DriverOptions& config() const { return cfg_; }
  Clock& clock() const { return clock_; }
  const Feedback& feedback() const { return fb_; }
  const Vector7d& last_target() const { return last_target_; }
  const DriverStats& stats() const { return stats_; }
  bool have_feedback() const { return have_fb_; }

 private:
  CycleStatus exchange(const Vector7d& target, std::uint16_t controlword) noexcept;
  Vector7d hold_target() const noexcept;
  void require_within_limits();  ///< bring-up: throws CanError (out-of-range) if the arm is outside its limits
  /// Keeps the first fault; returns the detail to fill in (a scratch one when a fault is kept).
  FaultDetail& set_fault(DriverFault f) noexcept;
  void handle(const Received& r, bool& fresh, bool& late_seen) noexcept;
  CanBus& bus_;
  DriverOptions cfg_;
  Clock& clock_;
  std::string bus_name_;
  std::uint8_t sync_ = 0;
  Feedback fb_;
  bool have_fb_ = false;
  Feedback rx_;                     ///< the answer being received (TPDO1-3), across cycles
  bool rx1_ = false, rx2_ = false;  ///< its TPDO1 / TPDO2 are in
  Vector7d last_target_ = Vector7d::Zero();
  bool have_target_ = false;
  Vector7d sent_target_ = Vector7d::Zero();  ///< the last target on the bus
  bool have_sent_ = false;
  bool bringing_up_ = false;  ///< controller faults are expected (and reset) during bring-up
  int missed_in_row_ = 0;
  bool late_in_row_ = false;  ///< a late answer came during the current run of missed cycles
  std::chrono::nanoseconds last_send_{0};
  FaultDetail detail_, scratch_;
  DriverStats stats_;
  std::uint16_t controlword_ = fw::cw::kShutdown;
};

/// The PA10 on CAN as the runtime's Arm: the driver above, its 7 joints as JointVector.
class Pa10Arm final : public Arm {
 public:
  Pa10Arm(CanBus& bus, const DriverOptions& cfg, Clock& clock = monotonic_clock());
  int joints() const noexcept override { return kNumJoints; }
  std::string name() const override;
  void bring_up() override;
  CycleStatus cycle(const JointVector& target) noexcept override;
  void hold_and_shutdown() noexcept override { driver_.hold_and_shutdown(); }
  const JointVector& position() const noexcept override { return q_; }
  const JointVector& last_target() const noexcept override { return target_; }
  DriverFault fault() const noexcept override { return driver_.fault(); }
  std::string fault_message() const override { return driver_.fault_message(); }
  const DriverStats& stats() const noexcept override { return driver_.stats(); }
  Pa10Driver& driver() { return driver_; }
  const Pa10Driver& driver() const { return driver_; }

 private:
  void mirror() noexcept {
    q_ = driver_.feedback().q_rad;
    target_ = driver_.last_target();
  }
  Pa10Driver driver_;
  std::string bus_name_;
  JointVector q_ = JointVector::Zero(kNumJoints), target_ = JointVector::Zero(kNumJoints);
};

}  // namespace pa10::drivers
