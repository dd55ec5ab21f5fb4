#pragma once
/// @file controller_emulator.hpp
/// The PA10 servo controller emulator: speaks firmware_iface's protocol on a CAN bus; joint
/// dynamics that track targets within velocity and acceleration limits; encoder quantisation;
/// the 3-missed-cycles watchdog (brake + fault, like the real one); joint-limit and e-stop
/// handling; fault injection on request (in-process or by a kIdFaultInject frame).
#include "pa10/compensator/parameters.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/pa10_driver.hpp"  // the PA10 sizes (kNumJoints, Vector7d)
#include "pa10/drivers/clock.hpp"

#include <atomic>
#include <chrono>
#include <mutex>

namespace pa10::vcan {

enum class InjectedFault : std::uint8_t {
  kNone = 0,
  kDrop = 1,           ///< answer no SYNC for `count` cycles
  kDelay = 2,          ///< answer `count` SYNCs `param` x 100 us late
  kCorrupt = 3,        ///< `count` feedback frames with a wrong DLC
  kBusOff = 4,         ///< silent for `count` cycles, then EMCY bus-off-recovered
  kStopAnswering = 5,  ///< silent from now on
  kOutOfRange = 6,     ///< `count` feedback sets with an impossible position
  kWrongSequence = 7,  ///< `count` feedback sets answering the wrong SYNC
};

struct EmulatorOptions {
  Vector7d lower_rad = Vector7d::Constant(-3.0);
  Vector7d upper_rad = Vector7d::Constant(3.0);
  Vector7d initial_rad = Vector7d::Zero();
  double max_velocity_rad_s = 1.0;
  double max_acceleration_rad_s2 = 10.0;
  double max_step_rad = 0.02;  ///< targets jumping further per cycle are refused (fault)
  int watchdog_cycles = fw::kWatchdogCycles;
  /// The controller's cycle (2 ms on the PA10). Only the user-mode Linux integration tests set a
  /// longer one: UML cannot hold 2 ms (docs/can-protocol.md, "Cycle time under UML").
  std::chrono::microseconds cycle_period{fw::kCycleUs};
  std::chrono::milliseconds heartbeat_period{100};
  /// Another cycle, with the per-cycle step bound scaled to it (joint speeds are per second), as
  /// drivers::DriverOptions::set_cycle does for the driver.
  void set_cycle(std::chrono::microseconds period) {
    max_step_rad = max_step_rad * static_cast<double>(period.count()) / static_cast<double>(cycle_period.count());
    cycle_period = period;
  }
};

struct EmulatorSnapshot {
  Vector7d q_rad = Vector7d::Zero();  ///< true (unquantised) joint angles
  Vector7d v_rad_s = Vector7d::Zero();
  fw::State state = fw::State::kSwitchOnDisabled;
  bool brake_engaged = true;
  fw::ErrorCode last_error = fw::ErrorCode::kNone;
  long syncs = 0, commands = 0, watchdog_trips = 0;
  /// Longest time between two of the emulator's own ticks: a stall of the emulator itself
  /// (its host not scheduling it), which no watchdog of a real controller would see.
  std::chrono::nanoseconds max_tick_gap{0};
  std::chrono::nanoseconds last_command_time{0};  ///< steady clock
  std::chrono::nanoseconds brake_time{0};          ///< when the watchdog braked (steady clock)
  /// At the watchdog's trip: the time since the last command (3 cycles and more when the
  /// commands really stopped).
  std::chrono::nanoseconds watchdog_silence{0};
};

class ControllerEmulator {
 public:
  /// `clock` times the controller's cycle, its watchdog and its timestamps.
  ControllerEmulator(drivers::CanBus& bus, const EmulatorOptions& cfg, drivers::Clock& clock = drivers::monotonic_clock());
  /// Serve on this thread until `stop` becomes true (real time: receive frames, tick every cycle).
  void run(const std::atomic<bool>& stop);
  EmulatorSnapshot snapshot() const;
  void inject(InjectedFault f, int count, int param = 0);

  // Stepped use (simulated time, vcan/sim.hpp): the simulation calls these on its one thread
  // instead of run(). A delayed answer (InjectedFault::kDelay) is then sent when due; run()
  // sleeps its thread instead, so that under a slow kernel the lateness adds up as before.
  /// A frame arrives.
  void deliver(const drivers::Received& r);
  /// When the next tick, heartbeat or delayed answer is due.
  std::chrono::nanoseconds next_due() const;
  /// Run what is due at `now`.
  void service(std::chrono::nanoseconds now);

 private:
  void reset_timing(std::chrono::nanoseconds now);
  void on_frame(const drivers::Received& r);
  void on_sync(std::uint8_t counter);
  void tick(double dt);
  void fault(fw::ErrorCode e, std::uint8_t joint = 0);
  void send_feedback(std::uint8_t counter);

  drivers::CanBus& bus_;
  EmulatorOptions cfg_;
  drivers::Clock& clock_;
  bool threaded_ = false;  ///< run() serves: a delayed answer sleeps the thread
  std::chrono::nanoseconds next_tick_{0}, next_hb_{0}, last_tick_{0};
  struct Deferred {
    std::int64_t due_ns = 0;
    std::uint8_t counter = 0;
  };
  std::array<Deferred, 8> deferred_{};  ///< delayed answers (stepped), in due order
  std::size_t n_deferred_ = 0;
  mutable std::mutex m_;
  EmulatorSnapshot s_;
  /// Copy of s_ published after every tick and frame under its own short-held lock, so that
  /// readers (the tracker emulator, tests) never hold up the controller loop.
  mutable std::mutex pub_m_;
  EmulatorSnapshot pub_;
  void publish() {
    std::lock_guard<std::mutex> l(pub_m_);
    pub_ = s_;
  }
  fw::NmtState nmt_ = fw::NmtState::kPreOperational;
  std::uint8_t last_sync_ = 0;
  std::array<std::int32_t, 7> pending_{};
  bool got1_ = false, got2_ = false;
  Vector7d target_ = Vector7d::Zero();
  bool have_target_ = false;
  InjectedFault inj_ = InjectedFault::kNone;
  int inj_count_ = 0, inj_param_ = 0;
  std::uint16_t prev_cw_ = 0;
  int ticks_without_command_ = 0;
};

}  // namespace pa10::vcan
