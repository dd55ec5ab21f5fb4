#pragma once
/// @file pa10_driver.hpp
/// The PA10 driver: brings the servo controller through its CiA 402 states, streams joint
/// targets every cycle (the driver is the SYNC producer), decodes feedback, counts missed
/// cycles, and faults safely when feedback stops, is late or malformed. It never sends a target
/// outside the joint limits or beyond the per-cycle step bound (docs/can-protocol.md).
#include "pa10/compensator/parameters.hpp"
#include "pa10/drivers/can_bus.hpp"

#include <chrono>
#include <string>
#include <string_view>

namespace pa10::drivers {

enum class DriverFault : int {
  kNone = 0,
  kFeedbackTimeout,   ///< max_missed consecutive cycles without a complete answer in time
  kWrongDlc,
  kUnknownId,
  kOutOfRange,        ///< a position or statusword that cannot be
  kSequenceGap,       ///< feedback answering neither this SYNC nor the previous one
  kControllerFault,   ///< the controller reported a fault (EMCY or statusword)
  kBusOff,
  kBringUpFailed,
  kLateFeedback,      ///< max_missed cycles without an answer in time, answers coming late instead;
                      ///< or an answer to a SYNC max_feedback_age or more cycles old
};
std::string_view to_string(DriverFault f);

enum class CycleStatus : int {
  kOk = 0,
  kTargetRefused,  ///< outside limits / beyond the step bound: the previous target was sent instead
  kMissedFeedback, ///< no complete feedback this cycle (not yet a fault)
  kFaulted,        ///< the driver is in fault: nothing but hold/stop is sent
};

struct DriverConfig {
  Vector7d lower_rad = Vector7d::Constant(-3.0);
  Vector7d upper_rad = Vector7d::Constant(3.0);
  double max_step_rad = 0.01;  ///< per 2 ms cycle and joint (5 rad/s)
  /// How long after its SYNC the driver waits for the answer before the next cycle goes out
  /// (the cycle call blocks at most this long; the rest of the 2 ms is the caller's).
  std::chrono::microseconds feedback_timeout{1500};
  /// The bus cycle (2 ms on the PA10; longer only for the user-mode Linux tests). Used by the
  /// driver's own bring-up and shutdown sequences; the caller paces cycle().
  std::chrono::microseconds cycle_period{2000};
  /// Another bus cycle: the feedback window stays 3/4 of it, and the step bound stays the same
  /// joint speed (0.01 rad per 2 ms = 5 rad/s).
  void set_cycle(std::chrono::microseconds period) {
    max_step_rad = max_step_rad * static_cast<double>(period.count()) / static_cast<double>(cycle_period.count());
    cycle_period = period;
    feedback_timeout = period * 3 / 4;
  }
  int max_missed = 3;        ///< consecutive cycles without an answer in time (before the next SYNC) -> fault
  int max_feedback_age = 3;  ///< feedback answering a SYNC this many cycles old -> late-feedback fault
};

struct Feedback {
  Vector7d q_rad = Vector7d::Zero();
  std::uint16_t statusword = 0;
  fw::State state = fw::State::kNotReadyToSwitchOn;
  std::uint8_t sequence = 0;
  std::chrono::nanoseconds stamp{0};
};

struct DriverStats {
  long cycles = 0, missed = 0, late = 0, refused = 0;
  /// Longest time between two consecutive sends of SYNC + command: the controller's watchdog
  /// sees this gap (the caller's own scheduling included), not the caller's loop period.
  std::chrono::nanoseconds max_send_gap{0};
};

class Pa10Driver {
 public:
  Pa10Driver(CanBus& bus, const DriverConfig& cfg);
  /// NMT start, then shutdown -> switch on -> enable operation, one command per cycle, holding
  /// the actual position. Throws CanError naming the state it got stuck in.
  void bring_up(std::chrono::milliseconds timeout = std::chrono::milliseconds(2000));
  /// One cycle: SYNC + targets (or hold), wait for this cycle's feedback.
  CycleStatus cycle(const Vector7d& target_rad);
  /// Hold (quick stop at the last position), then disable voltage (servo off, brakes on).
  void hold_and_shutdown();
  /// Send a controlword without a new target (hold): for state changes and the e-stop.
  CycleStatus command(std::uint16_t controlword);

  DriverFault fault() const { return fault_; }
  const std::string& fault_message() const { return fault_msg_; }
  const Feedback& feedback() const { return fb_; }
  const Vector7d& last_target() const { return last_target_; }
  const DriverStats& stats() const { return stats_; }
  bool have_feedback() const { return have_fb_; }

 private:
  CycleStatus exchange(const Vector7d& target, std::uint16_t controlword);
  void set_fault(DriverFault f, const std::string& msg);
  CanBus& bus_;
  DriverConfig cfg_;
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
  std::chrono::steady_clock::time_point last_send_{};
  DriverFault fault_ = DriverFault::kNone;
  std::string fault_msg_;
  DriverStats stats_;
  std::uint16_t controlword_ = fw::cw::kShutdown;
};

}  // namespace pa10::drivers
