#pragma once
/// @file sim.hpp
/// Simulated time and an in-process CAN bus on it, for lockstep runs of the driver (and
/// everything above it) against the controller emulator: deterministic, at the real 2 ms cycle,
/// whatever the machine's scheduling. Used by the unit/in-process tests and by the embedded
/// default (`--can loopback`); the integration tests over vcan0 run on the real clock.
///
/// Time moves only when the thread that drives the simulation waits: Clock::sleep_until (the
/// pacer) or a bus receive with a timeout. Waiting runs every event that falls due in between,
/// in time order, on that thread: frame deliveries (a constant wire latency after the send), the
/// emulator's ticks, heartbeats and delayed answers. One thread drives a simulation; other
/// threads may read now() and the emulator's snapshot. Nothing here allocates once set up.
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/clock.hpp"
#include "pa10/vcan/controller_emulator.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pa10::vcan {

/// Something that acts at simulated times (next_due() = never: nanoseconds::max()).
class SimSource {
 public:
  virtual ~SimSource() = default;
  virtual std::chrono::nanoseconds next_due() const = 0;
  /// Run what is due at `now` (called with now == next_due()); must move next_due() on.
  virtual void run_due(std::chrono::nanoseconds now) = 0;
};

class SimClock final : public drivers::Clock {
 public:
  explicit SimClock(std::chrono::nanoseconds start = std::chrono::seconds(1)) : now_(start.count()) {}
  std::chrono::nanoseconds now() override { return std::chrono::nanoseconds(now_.load()); }
  /// Advance to `t`; with a pace (set_pace), then also wait until the wall clock has caught up.
  void sleep_until(std::chrono::nanoseconds t) override;
  /// 0 (default): time runs as fast as the simulation computes. 1: simulated time never runs
  /// ahead of the wall clock (a run takes as long as on the arm, e.g. while a tracker on another
  /// thread measures), and the protocol still sees only simulated time: a stall of the machine
  /// delays the simulation, it never makes a cycle late.
  void set_pace(double wall_per_sim) { pace_ = wall_per_sim; }
  /// Register before the run (the list is not changed while time moves).
  void add(SimSource& s) { sources_.push_back(&s); }
  void remove(SimSource& s);
  /// Earliest due time of any source.
  std::chrono::nanoseconds next_due() const;
  /// Run every event due up to `t` in time order, then set the time to `t` (never backwards).
  void advance_to(std::chrono::nanoseconds t);

 private:
  std::atomic<std::int64_t> now_;
  std::vector<SimSource*> sources_;
  double pace_ = 0;
  std::int64_t sim0_ = -1, wall0_ = 0;
};

/// An in-process CAN bus on simulated time. Every endpoint sees every frame the others send,
/// `latency` after the send. An endpoint with a handler gets its frames by a call at delivery
/// time (the stepped controller emulator); the others queue them for receive(), which advances
/// the clock while it waits.
class SimCanHub final : public SimSource {
 public:
  explicit SimCanHub(SimClock& clock, std::chrono::nanoseconds latency = std::chrono::microseconds(100));
  ~SimCanHub() override;
  SimCanHub(const SimCanHub&) = delete;
  SimCanHub& operator=(const SimCanHub&) = delete;
  using Handler = std::function<void(const drivers::Received&)>;
  /// A bus endpoint (the hub must outlive it).
  std::unique_ptr<drivers::CanBus> endpoint(const std::string& name, Handler handler = nullptr);
  SimClock& clock() { return clock_; }
  /// Frames dropped because the in-flight or a receive queue was full (a receive overrun).
  long overruns() const { return overruns_; }

  std::chrono::nanoseconds next_due() const override;
  void run_due(std::chrono::nanoseconds now) override;

  struct Endpoint;  // (sim.cpp)
  void send_from(Endpoint& from, const fw::Frame& f);

 private:
  struct InFlight {
    std::int64_t due = 0;
    std::uint64_t seq = 0;
    Endpoint* from = nullptr;
    fw::Frame frame;
  };
  static constexpr std::size_t kInFlight = 1024;
  SimClock& clock_;
  std::chrono::nanoseconds latency_;
  std::vector<Endpoint*> endpoints_;
  std::array<InFlight, kInFlight> flight_{};  ///< sorted by (due, seq), [0, n_flight_)
  std::size_t n_flight_ = 0;
  std::uint64_t seq_ = 0;
  long overruns_ = 0;
  friend struct Endpoint;
};

/// The controller emulator stepped on simulated time: its own endpoint on `hub` (frames are
/// delivered to it by call), its ticks, heartbeats and delayed answers as events of the clock.
class SimulatedController final : public SimSource {
 public:
  SimulatedController(SimCanHub& hub, const EmulatorOptions& cfg);
  ~SimulatedController() override;
  SimulatedController(const SimulatedController&) = delete;
  SimulatedController& operator=(const SimulatedController&) = delete;
  ControllerEmulator& emulator() { return *emu_; }
  std::chrono::nanoseconds next_due() const override { return emu_->next_due(); }
  void run_due(std::chrono::nanoseconds now) override { emu_->service(now); }

 private:
  SimCanHub& hub_;
  std::unique_ptr<drivers::CanBus> bus_;
  std::unique_ptr<ControllerEmulator> emu_;
};

/// A bus that fails on request, for the exit-path tests: the n-th call (counting from 1) of
/// try_send_batch or try_receive returns `error` (receive: -error) instead of reaching the bus,
/// or the n-th receive returns a bus-off error frame. Calls are counted per kind.
class FaultyBus final : public drivers::CanBus {
 public:
  explicit FaultyBus(drivers::CanBus& inner) : inner_(inner) {}
  void fail_send(long nth, int error) { send_fail_at_ = nth, send_error_ = error; }
  void fail_receive(long nth, int error) { recv_fail_at_ = nth, recv_error_ = error; }
  void bus_off_at_receive(long nth) { bus_off_at_ = nth; }
  /// From the n-th send on, every send fails (a bus that went away).
  void fail_sends_from(long nth, int error) { send_fail_from_ = nth, send_error_ = error; }
  enum class Kind { kSend, kReceive, kBusOff };
  /// The first call of `kind` at which `trigger()` is true fails (once; the trigger is asked at
  /// every call of that kind until then).
  void fail_when(std::function<bool()> trigger, Kind kind, int error) {
    trigger_ = std::move(trigger), trigger_kind_ = kind, trigger_error_ = error;
  }
  bool triggered() const { return triggered_; }
  long sends() const { return sends_; }
  long receives() const { return receives_; }

  void send(const fw::Frame& f) override;
  void send_batch(const fw::Frame* frames, std::size_t n) override;
  std::optional<drivers::Received> receive(std::chrono::microseconds timeout) override;
  int try_send_batch(const fw::Frame* frames, std::size_t n) noexcept override;
  int try_receive(std::chrono::microseconds timeout, drivers::Received& out) noexcept override;
  void set_filters(const std::vector<std::uint32_t>& ids) override { inner_.set_filters(ids); }
  std::string name() const override { return inner_.name(); }

 private:
  drivers::CanBus& inner_;
  long sends_ = 0, receives_ = 0;
  bool fire(Kind k) {
    if (!trigger_ || triggered_ || trigger_kind_ != k || !trigger_()) return false;
    triggered_ = true;
    return true;
  }
  long send_fail_at_ = 0, send_fail_from_ = 0, recv_fail_at_ = 0, bus_off_at_ = 0;
  int send_error_ = 0, recv_error_ = 0;
  std::function<bool()> trigger_;
  Kind trigger_kind_ = Kind::kSend;
  int trigger_error_ = 0;
  bool triggered_ = false;
};

}  // namespace pa10::vcan
