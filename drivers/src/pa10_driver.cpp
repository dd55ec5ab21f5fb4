#include "pa10/drivers/pa10_driver.hpp"

#include <cmath>
#include <cstdio>
#include <thread>

namespace pa10::drivers {

std::string_view to_string(DriverFault f) {
  switch (f) {
    case DriverFault::kNone: return "none";
    case DriverFault::kFeedbackTimeout: return "feedback-timeout";
    case DriverFault::kWrongDlc: return "wrong-dlc";
    case DriverFault::kUnknownId: return "unknown-id";
    case DriverFault::kOutOfRange: return "out-of-range";
    case DriverFault::kSequenceGap: return "sequence-gap";
    case DriverFault::kControllerFault: return "controller-fault";
    case DriverFault::kBusOff: return "bus-off";
    case DriverFault::kBringUpFailed: return "bring-up-failed";
    case DriverFault::kLateFeedback: return "late-feedback";
  }
  return "?";
}

Pa10Driver::Pa10Driver(CanBus& bus, const DriverConfig& cfg) : bus_(bus), cfg_(cfg) {}

void Pa10Driver::set_fault(DriverFault f, const std::string& msg) {
  if (fault_ != DriverFault::kNone) return;  // keep the first cause
  fault_ = f;
  fault_msg_ = std::string(to_string(f)) + ": " + msg;
}

namespace {
std::string hex(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", v);
  return b;
}
}  // namespace

CycleStatus Pa10Driver::exchange(const Vector7d& target, std::uint16_t controlword) {
  ++stats_.cycles;
  // 1. Feedback: everything the controller sent since the last cycle, without blocking beyond
  //    `feedback_timeout` after our previous SYNC. TPDO1 and TPDO2 belong to the TPDO3 after them;
  //    a complete set answering one of the last `max_feedback_age` SYNCs is accepted.
  // The set being received (rx_, rx1_, rx2_) lives across cycles: a late answer whose frames
  // straddle this cycle's read (TPDO1-2 now, TPDO3 after) is completed in the next cycle, and
  // counted as late, not lost and counted as missing.
  bool& got1 = rx1_;
  bool& got2 = rx2_;
  bool fresh = false, late_seen = false;
  Feedback& f = rx_;
  const auto deadline = last_send_ + cfg_.feedback_timeout;
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    const bool waiting = sync_ != 0 && !fresh && now < deadline;
    auto r = bus_.receive(waiting ? std::chrono::duration_cast<std::chrono::microseconds>(deadline - now)
                                  : std::chrono::microseconds(0));
    if (!r) break;
    if (r->error_frame) {
      if (r->bus_off) set_fault(DriverFault::kBusOff, "bus-off reported on " + bus_.name());
      continue;
    }
    const auto& fr = r->frame;
    const std::uint8_t want = fw::expected_dlc(fr.id);
    if (fr.id == fw::kIdFaultInject) continue;  // test hook for the emulator, not ours
    if (want == 0 || fr.id == fw::kIdSync || fr.id == fw::kIdRpdo1 || fr.id == fw::kIdRpdo2 || fr.id == fw::kIdRpdo3 ||
        fr.id == fw::kIdNmt) {
      set_fault(DriverFault::kUnknownId, "frame " + hex(fr.id) + " is not one the controller sends");
      continue;
    }
    if (fr.dlc != want) {
      set_fault(DriverFault::kWrongDlc, "frame " + hex(fr.id) + " has DLC " + std::to_string(fr.dlc) + ", expected " + std::to_string(want));
      continue;
    }
    if (fr.id == fw::kIdHeartbeat) continue;
    if (fr.id == fw::kIdEmcy) {
      const auto e = fw::decode_emcy(fr);
      if (e.code != fw::ErrorCode::kNone && !bringing_up_) {
        set_fault(DriverFault::kControllerFault, "EMCY " + std::string(fw::to_string(e.code)) + " (joint " + std::to_string(e.joint) + ")");
      }
      continue;
    }
    if (fr.id == fw::kIdTpdo1 || fr.id == fw::kIdTpdo2) {
      const auto p = fw::decode_positions(fr);
      const int base = fr.id == fw::kIdTpdo1 ? 0 : 3;
      for (int i = 0; i < 3; ++i) f.q_rad[base + i] = fw::to_rad(p.counts[i]);
      (fr.id == fw::kIdTpdo1 ? got1 : got2) = true;
      continue;
    }
    const auto s = fw::decode_status(fr);  // TPDO3
    const auto st = fw::state_from_statusword(s.statusword);
    if (!st) {
      set_fault(DriverFault::kOutOfRange, "statusword " + std::to_string(s.statusword) + " codes no state");
      continue;
    }
    // Age of the answer in cycles (SYNC counter 1..240).
    const int age = (static_cast<int>(sync_) - static_cast<int>(s.sequence) + fw::kSyncCounterMax) % fw::kSyncCounterMax;
    if (s.sequence == 0 || s.sequence > fw::kSyncCounterMax || age >= cfg_.max_feedback_age) {
      if (bringing_up_) {  // an answer to a previous session's SYNC: stale, not ours
        got1 = got2 = false;
        continue;
      }
      set_fault(age < 20 && s.sequence != 0 ? DriverFault::kLateFeedback : DriverFault::kSequenceGap,
                "feedback answers SYNC " + std::to_string(s.sequence) + ", the last SYNC sent was " + std::to_string(sync_));
      got1 = got2 = false;
      continue;
    }
    if (!(got1 && got2)) continue;  // incomplete set
    // On time = the answer to the last SYNC, there before the next SYNC goes out. A late answer
    // (to an older SYNC) is still the arm's position and is used, but the cycle counts as missed.
    if (age > 0) {
      ++stats_.late;
      late_seen = true;
    }
    f.q_rad[6] = fw::to_rad(s.joint7_counts);
    f.statusword = s.statusword;
    f.state = *st;
    f.sequence = s.sequence;
    f.stamp = r->timestamp;
    got1 = got2 = false;
    fresh = age == 0;
    for (int j = 0; j < 7; ++j) {
      // Beyond the joint limits by more than 0.05 rad is no real arm's position.
      if (f.q_rad[j] < cfg_.lower_rad[j] - 0.05 || f.q_rad[j] > cfg_.upper_rad[j] + 0.05) {
        set_fault(DriverFault::kOutOfRange, "joint " + std::to_string(j + 1) + " reports " + std::to_string(f.q_rad[j]) + " rad");
      }
    }
    if (fault_ == DriverFault::kNone) {
      fb_ = f;
      have_fb_ = true;
    }
    // (During bring-up a controller in fault is expected: fault reset is the way out.)
    if (f.state == fw::State::kFault && !bringing_up_) set_fault(DriverFault::kControllerFault, "statusword reports fault");
  }
  if (sync_ != 0) {
    if (fresh) {
      missed_in_row_ = 0;
      late_in_row_ = false;
    } else {
      ++stats_.missed;
      late_in_row_ = late_in_row_ || late_seen;
      if (++missed_in_row_ >= cfg_.max_missed) {
        if (late_in_row_) {
          set_fault(DriverFault::kLateFeedback, std::to_string(missed_in_row_) + " cycles without an answer in time (answers came late)");
        } else {
          set_fault(DriverFault::kFeedbackTimeout, std::to_string(missed_in_row_) + " cycles without new feedback");
        }
      }
    }
  }
  // 2. This cycle's SYNC and command. A fault found in step 1 already holds this cycle: quick
  //    stop at the last target sent, not the new one.
  const bool hold = fault_ != DriverFault::kNone;
  const Vector7d& send = hold && have_sent_ ? sent_target_ : target;
  if (hold) controlword = fw::cw::kQuickStop;
  sync_ = fw::next_sync_counter(sync_);
  std::array<std::int32_t, 7> c{};
  for (int j = 0; j < 7; ++j) c[j] = fw::to_counts(send[j]).value_or(0);
  const fw::Frame out[4] = {fw::encode_sync(sync_), fw::encode_positions(fw::kIdRpdo1, {{c[0], c[1], c[2]}}),
                            fw::encode_positions(fw::kIdRpdo2, {{c[3], c[4], c[5]}}),
                            fw::encode_command({c[6], controlword, sync_, controlword == fw::cw::kEnableOperation})};
  bus_.send_batch(out, 4);
  const auto sent_at = std::chrono::steady_clock::now();
  if (have_sent_) stats_.max_send_gap = std::max(stats_.max_send_gap, std::chrono::duration_cast<std::chrono::nanoseconds>(sent_at - last_send_));
  last_send_ = sent_at;
  sent_target_ = send;
  have_sent_ = true;
  if (fault_ != DriverFault::kNone) return CycleStatus::kFaulted;
  return fresh || stats_.cycles == 1 ? CycleStatus::kOk : CycleStatus::kMissedFeedback;
}

CycleStatus Pa10Driver::cycle(const Vector7d& target) {
  if (fault_ != DriverFault::kNone) {
    // Hold: quick stop at the last target; never a new one.
    exchange(have_target_ ? last_target_ : fb_.q_rad, fw::cw::kQuickStop);
    return CycleStatus::kFaulted;
  }
  bool ok = target.allFinite();
  for (int j = 0; ok && j < 7; ++j) {
    ok = target[j] >= cfg_.lower_rad[j] && target[j] <= cfg_.upper_rad[j] &&
         (!have_target_ || std::abs(target[j] - last_target_[j]) <= cfg_.max_step_rad);
  }
  if (!ok) {
    ++stats_.refused;
    const CycleStatus s = exchange(have_target_ ? last_target_ : fb_.q_rad, controlword_);
    return s == CycleStatus::kFaulted ? s : CycleStatus::kTargetRefused;
  }
  last_target_ = target;
  have_target_ = true;
  const CycleStatus s = exchange(target, controlword_);
  if (s == CycleStatus::kFaulted) last_target_ = sent_target_;  // the new target was not sent
  return s;
}

CycleStatus Pa10Driver::command(std::uint16_t controlword) {
  controlword_ = controlword;
  return exchange(have_target_ ? last_target_ : fb_.q_rad, controlword);
}

void Pa10Driver::bring_up(std::chrono::milliseconds timeout) {
  struct BringingUp {
    bool& b;
    explicit BringingUp(bool& x) : b(x) { b = true; }
    ~BringingUp() { b = false; }
  } bringing_up(bringing_up_);
  if (fault_ == DriverFault::kControllerFault) {  // a new bring-up is the recovery from it
    fault_ = DriverFault::kNone;
    fault_msg_.clear();
  }
  bus_.send(fw::encode_nmt(fw::NmtCommand::kStart));
  const auto end = std::chrono::steady_clock::now() + timeout;
  auto next = std::chrono::steady_clock::now();
  auto wait_cycle = [&] {
    next += cfg_.cycle_period;
    std::this_thread::sleep_until(next);
  };
  // First feedback: learn the actual position so that holding it is the first target.
  std::uint16_t cwd = fw::cw::kShutdown;
  if (fb_.state == fw::State::kFault) cwd = fw::cw::kFaultReset;
  while (std::chrono::steady_clock::now() < end) {
    const CycleStatus s = command(cwd);
    if (s == CycleStatus::kFaulted) throw CanError("PA10 bring-up: " + fault_msg_);
    if (have_fb_ && !have_target_) {
      last_target_ = fb_.q_rad;
      have_target_ = true;
    }
    if (have_fb_) {
      switch (fb_.state) {
        case fw::State::kFault: cwd = cwd == fw::cw::kFaultReset ? fw::cw::kShutdown : fw::cw::kFaultReset; break;
        case fw::State::kSwitchOnDisabled: cwd = fw::cw::kShutdown; break;
        case fw::State::kReadyToSwitchOn: cwd = fw::cw::kSwitchOn; break;
        case fw::State::kSwitchedOn: cwd = fw::cw::kEnableOperation; break;
        case fw::State::kOperationEnabled:
          controlword_ = fw::cw::kEnableOperation;
          last_target_ = fb_.q_rad;
          return;
        default: cwd = fw::cw::kDisableVoltage; break;
      }
    }
    wait_cycle();
  }
  set_fault(DriverFault::kBringUpFailed, std::string("stuck in ") + std::string(fw::to_string(fb_.state)));
  throw CanError("PA10 bring-up on " + bus_.name() + ": " + fault_msg_);
}

void Pa10Driver::hold_and_shutdown() {
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < 10; ++i) {  // quick stop, held for 20 ms
    command(fw::cw::kQuickStop);
    next += cfg_.cycle_period;
    std::this_thread::sleep_until(next);
  }
  for (int i = 0; i < 3; ++i) {
    command(fw::cw::kDisableVoltage);
    next += cfg_.cycle_period;
    std::this_thread::sleep_until(next);
  }
  bus_.send(fw::encode_nmt(fw::NmtCommand::kStop));
}

}  // namespace pa10::drivers
