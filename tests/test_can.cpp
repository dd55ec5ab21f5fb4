// CAN protocol round trips, bus load, state machine; driver + emulator over the in-process bus.
#include "pa10/drivers/pa10_driver.hpp"
#include "pa10/firmware_iface/protocol.hpp"
#include "pa10/vcan/controller_emulator.hpp"
#include "realtime.hpp"

#include <catch2/catch.hpp>

#include <future>
#include <thread>

using namespace pa10;

TEST_CASE("positions frames round-trip at every field boundary", "[can][protocol]") {
  for (std::int32_t a : {fw::kCountMin, -1, 0, 1, fw::kCountMax}) {
    for (std::int32_t b : {fw::kCountMax, 0, fw::kCountMin}) {
      const fw::PositionsFrame p{{a, b, -a - 1 < fw::kCountMin ? fw::kCountMin : -a - 1}};
      const auto f = fw::encode_positions(fw::kIdRpdo1, p);
      CHECK(f.dlc == 8);
      CHECK((f.data[7] & 0x80) == 0);  // bit 63 reserved
      CHECK(fw::decode_positions(f).counts == p.counts);
    }
  }
  for (double rad : {-2.5, -1e-6, 0.0, 3.7e-6, 1.0, fw::kPositionMaxRad}) {
    const auto c = fw::to_counts(rad);
    REQUIRE(c);
    CHECK(std::abs(fw::to_rad(*c) - rad) <= fw::kCountRad / 2 + 1e-15);
  }
  CHECK_FALSE(fw::to_counts(fw::kPositionMaxRad + fw::kCountRad));
  CHECK_FALSE(fw::to_counts(std::numeric_limits<double>::quiet_NaN()));
}

TEST_CASE("command, status, EMCY, SYNC, NMT and heartbeat frames round-trip", "[can][protocol]") {
  for (std::uint16_t cw : {std::uint16_t{0}, std::uint16_t{0xFFFF}, fw::cw::kEnableOperation}) {
    for (std::uint8_t seq : {std::uint8_t{0}, std::uint8_t{1}, std::uint8_t{240}, std::uint8_t{255}}) {
      for (std::int32_t j7 : {fw::kCountMin, 0, fw::kCountMax}) {
        for (bool br : {false, true}) {
          const fw::CommandFrame c{j7, cw, seq, br};
          const auto d = fw::decode_command(fw::encode_command(c));
          CHECK(d.joint7_counts == j7);
          CHECK(d.controlword == cw);
          CHECK(d.sequence == seq);
          CHECK(d.brake_release == br);
          const fw::StatusFrame s{j7, cw, seq, static_cast<std::uint8_t>(255 - seq)};
          const auto e = fw::decode_status(fw::encode_status(s));
          CHECK(e.joint7_counts == j7);
          CHECK(e.statusword == cw);
          CHECK(e.sequence == seq);
          CHECK(e.error_low == 255 - seq);
        }
      }
    }
  }
  const fw::Emergency em{fw::ErrorCode::kCommandTimeout, 0x81, 7, 0xDEADBEEF};
  const auto e2 = fw::decode_emcy(fw::encode_emcy(em));
  CHECK(e2.code == em.code);
  CHECK(e2.error_register == 0x81);
  CHECK(e2.joint == 7);
  CHECK(e2.detail == 0xDEADBEEF);
  CHECK(fw::encode_sync(240).data[0] == 240);
  CHECK(fw::next_sync_counter(240) == 1);
  CHECK(fw::next_sync_counter(1) == 2);
  CHECK(fw::encode_nmt(fw::NmtCommand::kStart).data[0] == 1);
  CHECK(fw::encode_heartbeat(fw::NmtState::kOperational).data[0] == 5);
  for (auto id : {fw::kIdSync, fw::kIdEmcy, fw::kIdTpdo1, fw::kIdTpdo2, fw::kIdTpdo3, fw::kIdRpdo1, fw::kIdRpdo2, fw::kIdRpdo3, fw::kIdHeartbeat}) {
    CHECK(fw::expected_dlc(id) > 0);
  }
  CHECK(fw::expected_dlc(0x123) == 0);
}

TEST_CASE("cyclic traffic fits in half of a 1 Mbit/s bus, worst-case stuffing", "[can][protocol]") {
  CHECK(fw::worst_case_frame_bits(8) == 135);
  CHECK(fw::worst_case_frame_bits(1) == 65);
  CHECK(fw::cyclic_bits_per_cycle() == 875);
  CHECK(fw::cyclic_bus_load() == Approx(0.4375));
}

TEST_CASE("CiA 402 state machine and statusword coding", "[can][protocol]") {
  using S = fw::State;
  using C = fw::Command;
  CHECK(fw::transition(S::kSwitchOnDisabled, C::kShutdown) == S::kReadyToSwitchOn);
  CHECK(fw::transition(S::kReadyToSwitchOn, C::kSwitchOn) == S::kSwitchedOn);
  CHECK(fw::transition(S::kSwitchedOn, C::kEnableOperation) == S::kOperationEnabled);
  CHECK(fw::transition(S::kOperationEnabled, C::kQuickStop) == S::kQuickStopActive);
  CHECK(fw::transition(S::kQuickStopActive, C::kDisableVoltage) == S::kSwitchOnDisabled);
  CHECK(fw::transition(S::kFault, C::kEnableOperation) == S::kFault);
  CHECK(fw::transition(S::kFault, C::kFaultReset) == S::kSwitchOnDisabled);
  CHECK(fw::transition(S::kOperationEnabled, C::kEmergencyStop) == S::kFault);
  CHECK(fw::transition(S::kSwitchOnDisabled, C::kEnableOperation) == S::kSwitchOnDisabled);  // no skipping
  CHECK(fw::decode_controlword(fw::cw::kShutdown) == C::kShutdown);
  CHECK(fw::decode_controlword(fw::cw::kSwitchOn) == C::kSwitchOn);
  CHECK(fw::decode_controlword(fw::cw::kEnableOperation) == C::kEnableOperation);
  CHECK(fw::decode_controlword(fw::cw::kQuickStop) == C::kQuickStop);
  CHECK(fw::decode_controlword(fw::cw::kDisableVoltage) == C::kDisableVoltage);
  CHECK(fw::decode_controlword(fw::cw::kFaultReset) == C::kFaultReset);
  for (int s = 0; s <= static_cast<int>(S::kFault); ++s) {
    const auto st = static_cast<S>(s);
    INFO(fw::to_string(st));
    CHECK(fw::state_from_statusword(fw::state_bits(st) | fw::sw::kRemote | fw::sw::kBrakeReleased) == st);
  }
}

namespace {
/// The in-process tests run the protocol at a 10 ms cycle, not the PA10's 2 ms. Every rule is
/// counted in cycles (docs/can-protocol.md). On this 2-core VM, idle, the test's threads were
/// sometimes not scheduled for 5-6 ms even at SCHED_FIFO (the VM's own scheduling): at 2 ms that
/// is the 3-cycle window, and 8 of 32 runs of this binary failed on it within half an hour. The
/// 2 ms cycle is exercised by the real-time loop tests (rt:, embedded) and by the vcan suite
/// natively on a kernel with CAN (20 ms under UML).
constexpr std::chrono::microseconds kCycle{10000};
constexpr double kCycleS = std::chrono::duration<double>(kCycle).count();
constexpr double kCycleMs = 1e3 * kCycleS;
drivers::DriverConfig driver_config() {
  drivers::DriverConfig c;
  c.set_cycle(kCycle);
  return c;
}
vcan::EmulatorConfig emulator_config() {
  vcan::EmulatorConfig c;
  c.set_cycle(kCycle);
  return c;
}
struct Rig {
  std::shared_ptr<drivers::LoopbackHub> hub = drivers::LoopbackHub::create();
  std::unique_ptr<drivers::CanBus> a = hub->endpoint("driver"), b = hub->endpoint("controller");
  vcan::ControllerEmulator emu;
  std::atomic<bool> stop{false};
  std::thread t;
  drivers::Pa10Driver drv;
  /// The driver side (this thread) and the controller side run SCHED_FIFO where granted, as the
  /// real-time loop and a real controller do; elsewhere they run as they are, and a measured
  /// stall repeats the test (stalled_into_watchdog).
  tools::RealtimeScope rt_driver{70};
  Rig() : emu(*b, emulator_config()), drv(*a, driver_config()) {
    // Returns once the controller thread is serving: its SCHED_FIFO + mlockall set-up can take
    // longer than the driver's 3-cycle bring-up allowance (seen under ThreadSanitizer).
    std::promise<void> serving;
    auto ready = serving.get_future();
    t = std::thread([this, &serving] {
      const tools::RealtimeScope rt_controller(80);
      serving.set_value();
      emu.run(stop);
    });
    ready.wait();
  }
  ~Rig() {
    stop = true;
    t.join();
  }
  /// The emulator braked on its watchdog (EMCY command-timeout) and a thread measurably was not
  /// scheduled: the driver did not send for longer than the watchdog window, or the emulator's
  /// own ticks were more than 1.5 cycles apart. The brake is the safe answer to that, but not
  /// what a test is about. The driver's side is measured where the watchdog sees it, between two
  /// sends: a preemption inside cycle() does not show in the test loop's period (once 9.5 ms
  /// between sends, 5.6 ms in the loop).
  bool stalled_into_watchdog() const {
    const double window_ms = kCycleMs * vcan::EmulatorConfig{}.watchdog_cycles;
    return drv.fault() == drivers::DriverFault::kControllerFault && emu.snapshot().last_error == fw::ErrorCode::kCommandTimeout &&
           (send_gap_ms() > window_ms || tick_gap_ms() > 1.5 * kCycleMs);
  }
  double send_gap_ms() const { return drv.stats().max_send_gap.count() / 1e6; }
  double tick_gap_ms() const { return emu.snapshot().max_tick_gap.count() / 1e6; }
  drivers::CycleStatus stream(double seconds, double amp = 0.05) {
    const Vector7d q0 = drv.feedback().q_rad;
    auto next = std::chrono::steady_clock::now();
    drivers::CycleStatus s = drivers::CycleStatus::kOk;
    for (int k = 0; k < seconds / kCycleS; ++k) {
      Vector7d q = q0;
      for (int j = 0; j < 7; ++j) q[j] += amp * std::sin(k * kCycleS * 3.0 + j) - amp * std::sin(j);
      s = drv.cycle(q);
      if (s == drivers::CycleStatus::kFaulted) return s;
      next += kCycle;
      std::this_thread::sleep_until(next);
    }
    return s;
  }
};
}  // namespace

TEST_CASE("a longer cycle scales the per-cycle step bounds of driver and emulator alike", "[can][protocol]") {
  using std::chrono::microseconds;
  drivers::DriverConfig d;
  vcan::EmulatorConfig e;
  const double d2 = d.max_step_rad, e2 = e.max_step_rad;
  d.set_cycle(microseconds(20000));
  e.set_cycle(microseconds(20000));
  CHECK(d.cycle_period == microseconds(20000));
  CHECK(e.cycle_period == microseconds(20000));
  CHECK(d.max_step_rad == Approx(10 * d2));
  CHECK(e.max_step_rad == Approx(10 * e2));
  CHECK(d.feedback_timeout == microseconds(15000));
  // The emulator still accepts every step the driver may send.
  CHECK(e.max_step_rad > d.max_step_rad);
  e.set_cycle(microseconds(2000));
  CHECK(e.max_step_rad == Approx(e2));
}

TEST_CASE("driver and emulator over the in-process bus: bring-up, motion, shutdown", "[can][loopback]") {
  // A run in which this thread measurably stalled past the watchdog is repeated, at most 3 times.
  for (int attempt = 0;; ++attempt) {
    Rig r;
    r.drv.bring_up();
    CHECK(r.emu.snapshot().state == fw::State::kOperationEnabled);
    CHECK_FALSE(r.emu.snapshot().brake_engaged);
    r.stream(1.0);
    if (r.stalled_into_watchdog() && attempt < 3) {
      WARN("stalled: " << r.send_gap_ms() << " ms between two sends, " << r.tick_gap_ms() << " ms between two emulator ticks, emulator braked; repeating");
      continue;
    }
    INFO("largest send gap " << r.send_gap_ms() << " ms, largest tick gap " << r.tick_gap_ms() << " ms; " << r.drv.fault_message());
    CHECK(r.drv.fault() == drivers::DriverFault::kNone);
    CHECK(r.drv.stats().cycles > 0.9 * 1.0 / kCycleS);
    // The arm follows: the actual position is within a few cycles' travel of the target.
    CHECK((r.emu.snapshot().q_rad - r.drv.last_target()).cwiseAbs().maxCoeff() < 0.01);
    r.drv.hold_and_shutdown();
    std::this_thread::sleep_for(kCycle * 5);
    CHECK(r.emu.snapshot().state == fw::State::kSwitchOnDisabled);
    CHECK(r.emu.snapshot().brake_engaged);
    break;
  }
}

TEST_CASE("watchdog: commands stop -> the emulator brakes within 3 cycles", "[can][loopback]") {
  // Repeated (at most 3 times) when measurably not about the watchdog's logic: the test thread
  // stalled into the watchdog while still streaming, or the emulator's own thread was not
  // scheduled for more than 1.5 cycles (its tick then comes late, and so does the brake).
  for (int attempt = 0;; ++attempt) {
    Rig r;
    r.drv.bring_up();
    const auto streamed = r.stream(0.2);
    std::this_thread::sleep_for(kCycle * 8);  // the driver "dies"
    const auto s = r.emu.snapshot();
    if (r.stalled_into_watchdog() && attempt < 3) {
      WARN("stalled: " << r.send_gap_ms() << " ms between two sends, " << r.tick_gap_ms() << " ms between two emulator ticks; repeating");
      continue;
    }
    INFO("largest send gap " << r.send_gap_ms() << " ms, largest tick gap " << r.tick_gap_ms() << " ms");
    CHECK(streamed != drivers::CycleStatus::kFaulted);
    CHECK(s.state == fw::State::kFault);
    CHECK(s.last_error == fw::ErrorCode::kCommandTimeout);
    CHECK(s.brake_engaged);
    CHECK(s.watchdog_trips == 1);
    const double reaction_ms = s.watchdog_silence.count() / 1e6;
    INFO("reaction " << reaction_ms << " ms");
    CHECK(reaction_ms > 3 * kCycleMs);
    CHECK(reaction_ms <= 4 * kCycleMs + 0.5);  // 3 cycles + one tick of the emulator's clock (+ 0.5 ms scheduling)
    // The silence is the time from the last command to the brake.
    CHECK(std::chrono::duration<double, std::milli>(s.brake_time - s.last_command_time).count() == Approx(reaction_ms));
    break;
  }
}

TEST_CASE("a late answer split across two cycles is completed and counted late, not lost", "[can][loopback]") {
  // The controller side by hand: no emulator, no timing but the driver's own 1.5 ms wait.
  auto hub = drivers::LoopbackHub::create();
  auto a = hub->endpoint("driver"), b = hub->endpoint("controller");
  drivers::Pa10Driver drv(*a, {});
  const std::uint16_t sw = fw::state_bits(fw::State::kSwitchOnDisabled) | fw::sw::kRemote;
  drv.command(fw::cw::kShutdown);  // SYNC 1
  b->send(fw::encode_positions(fw::kIdTpdo1, {{100, 200, 300}}));
  b->send(fw::encode_positions(fw::kIdTpdo2, {{400, 500, 600}}));
  CHECK(drv.command(fw::cw::kShutdown) == drivers::CycleStatus::kMissedFeedback);  // reads TPDO1-2 of SYNC 1; sends SYNC 2
  b->send(fw::encode_status({700, sw, 1, 0}));  // TPDO3 of SYNC 1, one cycle late
  CHECK(drv.command(fw::cw::kShutdown) == drivers::CycleStatus::kMissedFeedback);  // late: still missed
  CHECK(drv.fault() == drivers::DriverFault::kNone);
  CHECK(drv.stats().late == 1);
  REQUIRE(drv.have_feedback());
  CHECK(drv.feedback().sequence == 1);
  CHECK(drv.feedback().q_rad[0] == fw::to_rad(100));
  CHECK(drv.feedback().q_rad[5] == fw::to_rad(600));
  CHECK(drv.feedback().q_rad[6] == fw::to_rad(700));
}

TEST_CASE("injected faults are reported by name and the arm ends held", "[can][loopback]") {
  struct Case {
    vcan::InjectedFault f;
    int count;
    int param;
    drivers::DriverFault expect;
  };
  const Case cases[] = {
      {vcan::InjectedFault::kDrop, 5, 0, drivers::DriverFault::kFeedbackTimeout},
      {vcan::InjectedFault::kDelay, 40, static_cast<int>(15 * kCycleMs), drivers::DriverFault::kLateFeedback},  // 1.5 cycles
      {vcan::InjectedFault::kCorrupt, 1, 0, drivers::DriverFault::kWrongDlc},
      {vcan::InjectedFault::kBusOff, 10, 0, drivers::DriverFault::kFeedbackTimeout},
      {vcan::InjectedFault::kStopAnswering, 0, 0, drivers::DriverFault::kFeedbackTimeout},
      {vcan::InjectedFault::kOutOfRange, 1, 0, drivers::DriverFault::kOutOfRange},
      {vcan::InjectedFault::kWrongSequence, 1, 0, drivers::DriverFault::kSequenceGap},
  };
  for (const auto& c : cases) {
    // A stall of this test thread longer than the emulator's watchdog window makes the emulator
    // brake first (EMCY command-timeout): the safe answer, but not the fault under test. Such a
    // run is repeated, only when the stall is measured (Rig::stalled_into_watchdog), at most 3 times.
    for (int attempt = 0;; ++attempt) {
      Rig r;
      r.drv.bring_up();
      r.stream(0.1);
      r.emu.inject(c.f, c.count, c.param);
      const auto s = r.stream(0.3);
      const double send_gap_ms = r.send_gap_ms();
      if (r.stalled_into_watchdog() && attempt < 3) {
        WARN("fault " << static_cast<int>(c.f) << ": stalled, " << send_gap_ms << " ms between two sends, " << r.tick_gap_ms()
                       << " ms between two emulator ticks, emulator braked first; repeating");
        continue;
      }
      INFO("fault " << static_cast<int>(c.f) << ": driver says " << r.drv.fault_message() << " (largest send gap " << send_gap_ms
                    << " ms; emulator: largest tick gap " << r.tick_gap_ms() << " ms, watchdog silence "
                    << r.emu.snapshot().watchdog_silence.count() / 1e6 << " ms)");
      CHECK(s == drivers::CycleStatus::kFaulted);
      CHECK(r.drv.fault() == c.expect);
      const Vector7d held = r.drv.last_target();
      for (int i = 0; i < 20; ++i) r.drv.cycle(held + Vector7d::Constant(0.001 * i));  // further targets are not sent
      CHECK((r.drv.last_target() - held).norm() == 0.0);
      std::this_thread::sleep_for(kCycle * 10);
      const auto e = r.emu.snapshot();
      CHECK(e.v_rad_s.norm() < 1e-9);  // standing still
      CHECK(e.brake_engaged);
      break;
    }
  }
}
