// Checks a `candump -L` capture of the pa10cal CAN protocol (used by the vcan integration tests).
//   pa10_capture_check motion FILE   frame ids and counts per cycle, SYNC period, gaps
//   pa10_capture_check watchdog FILE last command -> EMCY command-timeout reaction time
// Prints the measured numbers; exits 1 when a check fails.
#include "pa10/compensator/bench_stats.hpp"
#include "pa10/firmware_iface/protocol.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace pa10;

struct Rec {
  double t;
  fw::Frame f;
};

static std::vector<Rec> load(const std::string& path) {
  std::ifstream in(path);
  std::vector<Rec> v;
  std::string line;
  while (std::getline(in, line)) {
    // (1702563456.123456) vcan0 081#0102030405060708
    const auto l = line.find('('), r = line.find(')'), h = line.find('#');
    if (l == std::string::npos || r == std::string::npos || h == std::string::npos) continue;
    Rec rec{};
    rec.t = std::stod(line.substr(l + 1, r - l - 1));
    const auto sp = line.rfind(' ', h);
    rec.f.id = static_cast<std::uint32_t>(std::stoul(line.substr(sp + 1, h - sp - 1), nullptr, 16));
    const std::string hex = line.substr(h + 1);
    rec.f.dlc = static_cast<std::uint8_t>(hex.size() / 2);
    for (int i = 0; i < rec.f.dlc && i < 8; ++i) rec.f.data[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
    v.push_back(rec);
  }
  return v;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s motion|watchdog FILE\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1];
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
    check(syncs.size() > 4000, "SYNC frames: " + std::to_string(syncs.size()) + " (10 s at 2 ms = 5000)");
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
    const auto st = timing_stats(periods);
    std::printf("  SYNC period: median %.1f us, p99 %.1f us, max %.1f us\n", st.median, st.p99, st.max);
    check(st.median > 1900 && st.median < 2100, "median cycle 2 ms");
    check(max_gap <= 3 * 0.002, "no gap > 3 cycles (max " + std::to_string(max_gap * 1e3) + " ms)");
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
    std::printf("  watchdog reaction (last RPDO3 -> EMCY command-timeout): %.2f ms = %.2f cycles\n", reaction_ms, reaction_ms / 2);
    check(reaction_ms > 0 && reaction_ms <= 8.5, "brake within 3 cycles (+ one 2 ms emulator tick)");
  } else {
    return 2;
  }
  return fails ? 1 : 0;
}
