// CAN protocol round trips, bus load, state machine; driver + emulator over the in-process bus.
#include "pa10/drivers/pa10_driver.hpp"
#include "pa10/firmware_iface/protocol.hpp"
#include "pa10/vcan/controller_emulator.hpp"
#include "pa10/vcan/sim.hpp"

#include <catch2/catch.hpp>

#include <cerrno>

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
/// The driver and the controller emulator in lockstep on simulated time, at the PA10's 2 ms
/// cycle (vcan/sim.hpp): every rule counted in cycles is checked exactly, with no dependence on
/// how the machine schedules threads, and nothing is repeated. The real-time behaviour over a
/// real vcan0 is the integration suite's (tests/vcan).
using std::chrono::microseconds;
using std::chrono::nanoseconds;
constexpr auto kCycle = std::chrono::microseconds(2000);
constexpr double kCycleS = 0.002;
struct SimRig {
  vcan::SimClock clock;
  vcan::SimCanHub hub{clock};
  vcan::SimulatedController ctrl{hub, vcan::EmulatorOptions{}};
  vcan::ControllerEmulator& emu = ctrl.emulator();
  std::unique_ptr<drivers::CanBus> raw = hub.endpoint("driver");
  vcan::FaultyBus bus{*raw};
  drivers::Pa10Driver drv{bus, drivers::DriverOptions{}, clock};
  drivers::Pacer pacer{clock, kCycle};
  /// A frame on the bus from a third node (a scripted misbehaving controller, a tester).
  std::unique_ptr<drivers::CanBus> other = hub.endpoint("other");
  long cycles_to_fault = -1;
  /// Stream a smooth motion for `n` cycles, paced; stops at the first fault (cycles_to_fault).
  drivers::CycleStatus stream(int n, double amp = 0.05) {
    const Vector7d q0 = drv.feedback().q_rad;
    drivers::CycleStatus s = drivers::CycleStatus::kOk;
    for (int k = 0; k < n; ++k) {
      Vector7d q = q0;
      for (int j = 0; j < 7; ++j) q[j] += amp * std::sin(k * kCycleS * 3.0 + j) - amp * std::sin(j);
      s = drv.cycle(q);
      pacer.wait();
      if (s == drivers::CycleStatus::kFaulted) {
        cycles_to_fault = k + 1;
        return s;
      }
    }
    return s;
  }
  /// Let simulated time pass with nobody commanding.
  void idle(int cycles) { clock.advance_to(clock.now() + cycles * kCycle); }
};
}  // namespace

TEST_CASE("a longer cycle scales the per-cycle step bounds of driver and emulator alike", "[can][protocol]") {
  using std::chrono::microseconds;
  drivers::DriverOptions d;
  vcan::EmulatorOptions e;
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

TEST_CASE("driver and emulator in lockstep at 2 ms: bring-up, motion, shutdown", "[can][sim]") {
  SimRig r;
  r.drv.bring_up();
  CHECK(r.emu.snapshot().state == fw::State::kOperationEnabled);
  CHECK_FALSE(r.emu.snapshot().brake_engaged);
  CHECK(r.stream(500) == drivers::CycleStatus::kOk);  // 1 s
  INFO(r.drv.fault_message());
  CHECK(r.drv.fault() == drivers::DriverFault::kNone);
  CHECK(r.drv.stats().missed == 0);
  CHECK(r.drv.stats().late == 0);
  CHECK(r.drv.stats().max_send_gap == kCycle);  // paced exactly
  // The arm follows within a few cycles' travel.
  CHECK((r.emu.snapshot().q_rad - r.drv.last_target()).cwiseAbs().maxCoeff() < 0.01);
  CHECK(r.emu.snapshot().watchdog_trips == 0);
  r.drv.hold_and_shutdown();
  r.idle(5);
  CHECK(r.emu.snapshot().state == fw::State::kSwitchOnDisabled);
  CHECK(r.emu.snapshot().brake_engaged);
  CHECK(r.emu.snapshot().v_rad_s.norm() == 0.0);
}

TEST_CASE("the cycle waits for the answer at most feedback_timeout after its SYNC", "[can][sim]") {
  SimRig r;
  r.drv.bring_up();
  r.stream(10);
  r.emu.inject(vcan::InjectedFault::kStopAnswering, 0);
  const nanoseconds t0 = r.clock.now();
  r.drv.cycle(r.drv.last_target());  // answers the last SYNC: on time
  r.pacer.wait();
  const nanoseconds sent = r.clock.now();
  r.drv.cycle(r.drv.last_target());  // no answer: waits until the window closes, no longer
  const nanoseconds waited = r.clock.now() - sent;
  CHECK(waited <= std::chrono::duration_cast<nanoseconds>(drivers::DriverOptions{}.feedback_timeout));
  CHECK(waited >= std::chrono::duration_cast<nanoseconds>(drivers::DriverOptions{}.feedback_timeout) - kCycle);
  CHECK(r.clock.now() - t0 < 2 * kCycle);
}

TEST_CASE("watchdog: commands stop -> the emulator brakes after exactly 3 cycles", "[can][sim]") {
  SimRig r;
  r.drv.bring_up();
  CHECK(r.stream(100) != drivers::CycleStatus::kFaulted);
  r.idle(8);  // the driver "dies"
  const auto s = r.emu.snapshot();
  CHECK(s.state == fw::State::kFault);
  CHECK(s.last_error == fw::ErrorCode::kCommandTimeout);
  CHECK(s.brake_engaged);
  CHECK(s.watchdog_trips == 1);
  // 3 cycles without a command trip on the emulator's 4th tick after the last command.
  CHECK(s.watchdog_silence > 3 * kCycle);
  CHECK(s.watchdog_silence <= 4 * kCycle);
  CHECK(s.brake_time - s.last_command_time == s.watchdog_silence);
}

TEST_CASE("missed and late answers below the limits are counted, not faults", "[can][sim]") {
  SimRig r;
  r.drv.bring_up();
  r.stream(20);
  r.emu.inject(vcan::InjectedFault::kDrop, 2);  // 2 < 3 missed cycles
  CHECK(r.stream(20) != drivers::CycleStatus::kFaulted);
  CHECK(r.drv.stats().missed == 2);
  r.emu.inject(vcan::InjectedFault::kDelay, 1, 30);  // one answer 1.5 cycles late
  CHECK(r.stream(20) != drivers::CycleStatus::kFaulted);
  INFO(r.drv.fault_message());
  CHECK(r.drv.fault() == drivers::DriverFault::kNone);
  CHECK(r.drv.stats().late == 1);
  CHECK(r.drv.stats().missed == 3);
  // Two drops, an answer, two drops: the count of missed cycles in a row starts again.
  r.emu.inject(vcan::InjectedFault::kDrop, 2);
  r.stream(3);
  r.emu.inject(vcan::InjectedFault::kDrop, 2);
  CHECK(r.stream(20) != drivers::CycleStatus::kFaulted);
}

TEST_CASE("injected faults are named in the cycle the rule says, and the same cycle holds", "[can][sim]") {
  struct Case {
    vcan::InjectedFault f;
    int count, param;
    drivers::DriverFault expect;
    long cycles;  ///< cycle() calls from the injection to the one that returns kFaulted
  };
  // The injection acts from the next SYNC on. Drop / stop / bus-off: the 3rd cycle without an
  // answer faults (the cycle after the SYNC that got none reads nothing). Delay by 1.5 cycles:
  // every answer arrives one cycle late, so 3 missed cycles in a row with late answers. Corrupt,
  // out-of-range, wrong sequence: the cycle that reads the bad answer.
  const Case cases[] = {
      {vcan::InjectedFault::kDrop, 5, 0, drivers::DriverFault::kFeedbackTimeout, 4},
      {vcan::InjectedFault::kStopAnswering, 0, 0, drivers::DriverFault::kFeedbackTimeout, 4},
      {vcan::InjectedFault::kBusOff, 10, 0, drivers::DriverFault::kFeedbackTimeout, 4},
      {vcan::InjectedFault::kDelay, 40, 30, drivers::DriverFault::kLateFeedback, 4},
      {vcan::InjectedFault::kCorrupt, 1, 0, drivers::DriverFault::kWrongDlc, 2},
      {vcan::InjectedFault::kOutOfRange, 1, 0, drivers::DriverFault::kOutOfRange, 2},
      {vcan::InjectedFault::kWrongSequence, 1, 0, drivers::DriverFault::kSequenceGap, 2},
  };
  for (const auto& c : cases) {
    SimRig r;
    r.drv.bring_up();
    r.stream(50);
    r.emu.inject(c.f, c.count, c.param);
    const auto s = r.stream(150);
    INFO("fault " << static_cast<int>(c.f) << ": " << r.drv.fault_message());
    CHECK(s == drivers::CycleStatus::kFaulted);
    CHECK(r.drv.fault() == c.expect);
    CHECK(r.cycles_to_fault == c.cycles);
    CHECK(r.drv.fault_message().rfind(std::string(drivers::to_string(c.expect)), 0) == 0);
    // The faulting cycle sent quick stop: the emulator is stopping, not following.
    r.idle(1);
    const auto e0 = r.emu.snapshot();
    CHECK((e0.state == fw::State::kQuickStopActive || e0.state == fw::State::kFault));
    const Vector7d held = r.drv.last_target();
    for (int i = 0; i < 20; ++i) {
      r.drv.cycle(held + Vector7d::Constant(0.001 * i));  // further targets are not sent
      r.pacer.wait();
    }
    CHECK((r.drv.last_target() - held).norm() == 0.0);
    r.drv.hold_and_shutdown();
    r.idle(10);
    const auto e = r.emu.snapshot();
    CHECK(e.v_rad_s.norm() == 0.0);  // standing still
    CHECK(e.brake_engaged);
    CHECK((e.state == fw::State::kSwitchOnDisabled || e.state == fw::State::kFault));  // servo off
  }
}

TEST_CASE("frames the controller never sends are faults, heartbeat and the test hook are not", "[can][sim]") {
  for (const auto& [frame, expect] : std::vector<std::pair<fw::Frame, drivers::DriverFault>>{
           {fw::Frame{0x123, 8, {}}, drivers::DriverFault::kUnknownId},
           {fw::encode_sync(5), drivers::DriverFault::kUnknownId},  // a second SYNC producer
           {fw::Frame{fw::kIdEmcy, 3, {}}, drivers::DriverFault::kWrongDlc},
           {fw::encode_emcy({fw::ErrorCode::kJointLimit, 1, 4, 0}), drivers::DriverFault::kControllerFault},
           {fw::encode_heartbeat(fw::NmtState::kOperational), drivers::DriverFault::kNone},
           {fw::Frame{fw::kIdFaultInject, 8, {}}, drivers::DriverFault::kNone},
       }) {
    SimRig r;
    r.drv.bring_up();
    r.stream(10);
    r.other->send(frame);
    r.stream(5);
    INFO("frame 0x" << std::hex << frame.id << ": " << r.drv.fault_message());
    CHECK(r.drv.fault() == expect);
    if (expect == drivers::DriverFault::kNone) continue;
    // Sent at a cycle boundary, after that cycle's read: it arrives during the first cycle's
    // period and the second cycle reads it.
    CHECK(r.cycles_to_fault == 2);
  }
}

TEST_CASE("a failing bus is a driver fault, never an exception, and the arm still ends servo-off", "[can][sim]") {
  struct Case {
    const char* what;
    std::function<void(vcan::FaultyBus&)> arm;
    drivers::DriverFault expect;
  };
  const Case cases[] = {
      {"send fails (ENOBUFS)", [](vcan::FaultyBus& b) { b.fail_send(b.sends() + 3, ENOBUFS); }, drivers::DriverFault::kSendFailed},
      {"send fails (ENETDOWN)", [](vcan::FaultyBus& b) { b.fail_send(b.sends() + 1, ENETDOWN); }, drivers::DriverFault::kSendFailed},
      {"receive fails", [](vcan::FaultyBus& b) { b.fail_receive(b.receives() + 2, EIO); }, drivers::DriverFault::kReceiveFailed},
      {"bus-off error frame", [](vcan::FaultyBus& b) { b.bus_off_at_receive(b.receives() + 1); }, drivers::DriverFault::kBusOff},
  };
  for (const auto& c : cases) {
    SimRig r;
    r.drv.bring_up();
    r.stream(20);
    c.arm(r.bus);
    CHECK(r.stream(20) == drivers::CycleStatus::kFaulted);
    INFO(c.what << ": " << r.drv.fault_message());
    CHECK(r.drv.fault() == c.expect);
    r.drv.hold_and_shutdown();
    r.idle(10);
    const auto e = r.emu.snapshot();
    CHECK(e.brake_engaged);
    CHECK(e.v_rad_s.norm() == 0.0);
    CHECK((e.state == fw::State::kSwitchOnDisabled || e.state == fw::State::kFault));
  }
  // A bus that went away for good: hold_and_shutdown() returns, and the controller's watchdog
  // brakes the arm.
  SimRig r;
  r.drv.bring_up();
  r.stream(20);
  r.bus.fail_sends_from(r.bus.sends() + 1, ENETDOWN);
  CHECK(r.stream(5) == drivers::CycleStatus::kFaulted);
  r.drv.hold_and_shutdown();
  r.idle(10);
  CHECK(r.emu.snapshot().last_error == fw::ErrorCode::kCommandTimeout);
  CHECK(r.emu.snapshot().brake_engaged);
}

TEST_CASE("targets beyond the step bound or the limits are refused, the previous one is sent", "[can][sim]") {
  SimRig r;
  r.drv.bring_up();
  r.stream(5);
  const Vector7d q = r.drv.last_target();
  CHECK(r.drv.cycle(q + Vector7d::Constant(0.02)) == drivers::CycleStatus::kTargetRefused);
  CHECK(r.drv.last_target() == q);
  Vector7d nan = q;
  nan[3] = std::numeric_limits<double>::quiet_NaN();
  r.pacer.wait();
  CHECK(r.drv.cycle(nan) == drivers::CycleStatus::kTargetRefused);
  r.pacer.wait();
  CHECK(r.drv.cycle(q + Vector7d::Constant(0.005)) == drivers::CycleStatus::kOk);
  CHECK(r.drv.stats().refused == 2);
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


TEST_CASE("bring-up refuses an arm outside its joint limits (no frame carries a target outside them)", "[can][sim]") {
  // Found by fuzz/fuzz_can_frames: holding "where the arm reports to be" could send a target up to
  // position_margin_rad beyond the limits.
  vcan::SimClock clock;
  vcan::SimCanHub hub{clock};
  vcan::EmulatorOptions ec;
  ec.initial_rad[1] = 3.03;  // the driver's limits are +-3 rad
  vcan::SimulatedController ctrl{hub, ec};
  auto raw = hub.endpoint("driver");
  drivers::Pa10Driver drv(*raw, drivers::DriverOptions{}, clock);
  CHECK_THROWS_WITH(drv.bring_up(), Catch::Contains("outside its joint limits") && Catch::Contains("joint 2"));
  CHECK(drv.fault() == drivers::DriverFault::kOutOfRange);
  drv.hold_and_shutdown();
  clock.advance_to(clock.now() + 10 * kCycle);
  CHECK(ctrl.emulator().snapshot().state != fw::State::kOperationEnabled);
  CHECK(ctrl.emulator().snapshot().last_error != fw::ErrorCode::kJointLimit);
}
