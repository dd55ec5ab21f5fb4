// Checks a `candump -L` capture of the pa10cal CAN protocol (used by the vcan integration tests).
//   pa10_capture_check motion FILE [CYCLE_US] [SECONDS]  frame ids and counts per cycle, SYNC period, gaps
//   pa10_capture_check watchdog FILE [CYCLE_US]         last command -> EMCY command-timeout reaction
//   pa10_capture_check soak FILE                        injected fault -> quick stop, in cycles
// CYCLE_US is the bus cycle the run used (2000 unless the run was slowed down for UML).
// Prints the measured numbers; exits 1 when a check fails.
#include "pa10/compensator/stats.hpp"
#include "pa10/firmware_iface/protocol.hpp"
#include "pa10/vcan/controller_emulator.hpp"
#include "candump.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace pa10;

using Rec = test::CapturedFrame;
static std::vector<Rec> load(const std::string& path) { return test::load_candump(path); }

int main(int argc, char** argv) {
  if (argc < 3 || argc > 5) {
    std::fprintf(stderr, "usage: %s motion|watchdog FILE [CYCLE_US] [SECONDS]\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
  const double cycle_s = (argc > 3 ? std::atof(argv[3]) : 2000.0) * 1e-6;
  const double seconds = argc > 4 ? std::atof(argv[4]) : 10.0;
  const double expected = seconds / cycle_s;
  const auto recs = load(argv[2]);
  std::printf("capture: %zu frames\n", recs.size());
  int fails = 0;
  auto check = [&](bool ok, const std::string& what) {
    std::printf("  [%s] %s\n", ok ? "ok" : "FAIL", what.c_str());
    fails += !ok;
  };
  if (mode == "motion") {
    std::vector<std::size_t> syncs;
    for (std::size_t i = 0; i < recs.size(); ++i) {
      if (recs[i].f.id == fw::kIdSync) syncs.push_back(i);
    }
    check(static_cast<double>(syncs.size()) > 0.8 * expected,
          "SYNC frames: " + std::to_string(syncs.size()) + " (" + std::to_string(seconds) + " s at " + std::to_string(cycle_s * 1e3) +
              " ms = " + std::to_string(static_cast<long>(expected)) + ")");
    std::vector<double> periods;
    double max_gap = 0;
    long complete = 0, cycles = 0;
    for (std::size_t k = 0; k + 1 < syncs.size(); ++k) {
      const double dt = recs[syncs[k + 1]].t - recs[syncs[k]].t;
      periods.push_back(dt * 1e6);
      max_gap = std::max(max_gap, dt);
      std::map<std::uint32_t, int> n;
      for (std::size_t i = syncs[k] + 1; i < syncs[k + 1]; ++i) ++n[recs[i].f.id];
      ++cycles;
      const bool ok = n[fw::kIdRpdo1] == 1 && n[fw::kIdRpdo2] == 1 && n[fw::kIdRpdo3] == 1 && n[fw::kIdTpdo1] == 1 &&
                      n[fw::kIdTpdo2] == 1 && n[fw::kIdTpdo3] == 1;
      complete += ok;
      for (const auto& [id, c] : n) {
        if (fw::expected_dlc(id) == 0) check(false, "unknown frame id " + std::to_string(id));
      }
    }
    const auto st = summarize(periods);
    std::printf("  SYNC period: median %.1f us, p99 %.1f us, max %.1f us\n", st.median, st.p99, st.max);
    check(st.median > 0.95e6 * cycle_s && st.median < 1.05e6 * cycle_s, "median cycle " + std::to_string(cycle_s * 1e3) + " ms");
    check(max_gap <= 3 * cycle_s, "no gap > 3 cycles (max " + std::to_string(max_gap * 1e3) + " ms = " +
                                      std::to_string(max_gap / cycle_s) + " cycles)");
    const double frac = cycles ? static_cast<double>(complete) / static_cast<double>(cycles) : 0;
    std::printf("  cycles with exactly RPDO1-3 + TPDO1-3 after their SYNC: %ld of %ld (%.2f %%)\n", complete, cycles, 100 * frac);
    check(frac > 0.99, "frame ids and counts per cycle as documented (>= 99 % of cycles)");
  } else if (mode == "watchdog") {
    double last_cmd = -1, emcy = -1;
    for (const auto& r : recs) {
      if (r.f.id == fw::kIdRpdo3 && emcy < 0) last_cmd = r.t;
      if (r.f.id == fw::kIdEmcy && fw::decode_emcy(r.f).code == fw::ErrorCode::kCommandTimeout && emcy < 0) emcy = r.t;
    }
    check(last_cmd > 0, "a last command before the driver died");
    check(emcy > 0, "EMCY command-timeout sent");
    const double reaction_ms = (emcy - last_cmd) * 1e3;
    std::printf("  watchdog reaction (last RPDO3 -> EMCY command-timeout): %.2f ms = %.2f cycles\n", reaction_ms,
                reaction_ms / (cycle_s * 1e3));
    // 3 cycles without a command, counted in the emulator's ticks: the trip comes on the 4th tick
    // after the last command, so at most 4 cycles after it.
    check(reaction_ms > 0 && reaction_ms <= 4 * cycle_s * 1e3 + 0.5, "brake within 3 cycles (+ one emulator tick)");
  } else if (mode == "soak") {
    // For every CAN fault injected through the test hook (29-bit 0x1F0A1001, kind < 0x80): onset = the first
    // bad cycle, i.e. the first SYNC after it (the emulator acts on SYNCs); for a delay, the
    // first SYNC after it whose answer (TPDO3 with its counter) is not there before the next
    // SYNC: when the driver's own cycle stretched, a delayed answer can still come in time, and
    // that cycle is not bad. Held = the first RPDO3 after the onset whose controlword is quick
    // stop. Fault -> held in cycles = SYNCs from the onset to that RPDO3's SYNC. Counted in
    // SYNCs, the number cannot be inflated by a stall of the whole machine.
    long delays_in_time = 0;  // delay faults whose first SYNC(s) were still answered in time
    std::map<int, long> hist;
    long injected = 0, tracker = 0, not_stopping = 0;
    int worst = -1;
    std::size_t sync_i = 0;
    std::vector<std::size_t> sync_idx;
    for (std::size_t i = 0; i < recs.size(); ++i) {
      if (recs[i].f.id == fw::kIdSync) sync_idx.push_back(i);
    }
    auto answered_in_time = [&](std::size_t s) {
      if (s + 1 >= sync_idx.size()) return false;
      const int counter = recs[sync_idx[s]].f.data[0];
      for (std::size_t j = sync_idx[s] + 1; j < sync_idx[s + 1]; ++j) {
        if (recs[j].f.id == fw::kIdTpdo3 && fw::decode_status(recs[j].f).sequence == counter) return true;
      }
      return false;
    };
    for (std::size_t i = 0; i < recs.size(); ++i) {
      if (recs[i].f.id != fw::kIdFaultInject) continue;
      if (recs[i].f.data[0] >= fw::kInjectTrackerBase) {
        ++tracker;
        continue;
      }
      ++injected;
      while (sync_i < sync_idx.size() && sync_idx[sync_i] < i) ++sync_i;
      if (sync_i >= sync_idx.size()) break;
      std::size_t onset = sync_i;
      if (recs[i].f.data[0] == static_cast<std::uint8_t>(vcan::InjectedFault::kDelay)) {
        while (onset < sync_i + 40 && answered_in_time(onset)) ++onset;
        if (onset != sync_i) ++delays_in_time;
      }
      int cycles = -1;
      std::size_t k = onset;
      for (std::size_t j = sync_idx[onset]; j < recs.size(); ++j) {
        while (k + 1 < sync_idx.size() && sync_idx[k + 1] < j) ++k;
        if (recs[j].f.id == fw::kIdRpdo3 && fw::decode_command(recs[j].f).controlword == fw::cw::kQuickStop) {
          cycles = static_cast<int>(k - onset);
          break;
        }
        if (k - onset > 100) break;
      }
      if (cycles < 0) {
        ++not_stopping;  // e.g. injected while the arm was being disabled: nothing to hold
        continue;
      }
      ++hist[cycles];
      worst = std::max(worst, cycles);
      if (cycles > 3) {  // show what happened, frame by frame
        std::printf("  fault kind %d count %d at t = %.6f held after %d cycles:\n", recs[i].f.data[0], recs[i].f.data[1] | (recs[i].f.data[2] << 8),
                    recs[i].t, cycles);
        for (std::size_t j = i >= 8 ? i - 8 : 0; j < recs.size() && j < i + 48; ++j) {
          const auto& fr = recs[j].f;
          std::printf("    %.6f %s", recs[j].t, test::candump_id(fr.id).c_str());
          if (fr.id == fw::kIdSync) std::printf(" SYNC %d", fr.data[0]);
          if (fr.id == fw::kIdRpdo3) std::printf(" cw 0x%04X seq %d", fw::decode_command(fr).controlword, fw::decode_command(fr).sequence);
          if (fr.id == fw::kIdTpdo3) std::printf(" sw 0x%04X seq %d", fw::decode_status(fr).statusword, fw::decode_status(fr).sequence);
          if (fr.id == fw::kIdTpdo1) std::printf(" dlc %d", fr.dlc);
          std::printf("\n");
        }
      }
    }
    // The capture must be complete for the count to mean anything: SYNC counters consecutive
    // (a new session starts again at 1).
    long gaps = 0;
    for (std::size_t q = 1; q < sync_idx.size(); ++q) {
      const int a = recs[sync_idx[q - 1]].f.data[0], b = recs[sync_idx[q]].f.data[0];
      if (b != fw::next_sync_counter(static_cast<std::uint8_t>(a)) && b != 1) ++gaps;
    }
    std::printf("  SYNC frames %zu, counter gaps (frames the capture lost) %ld\n", sync_idx.size(), gaps);
    check(gaps == 0, "the capture is complete");
    std::printf("  CAN faults injected: %ld (tracker faults: %ld); followed by a hold: %ld; not (arm already stopping): %ld\n",
                injected, tracker, injected - not_stopping, not_stopping);
    std::printf("  delay faults whose first cycle(s) were still answered in time (onset moved to the first late one): %ld\n",
                delays_in_time);
    for (const auto& [c, n] : hist) std::printf("  fault -> held in %d cycles: %ld\n", c, n);
    check(injected > 0, "faults found in the capture");
    check(worst >= 0 && worst <= 3, "worst fault -> held: " + std::to_string(worst) + " cycles (<= 3)");
  } else {
    return 2;
  }
  return fails ? 1 : 0;
}
