// pa10-controller-emulator: the PA10 servo controller emulator as a process.
//   pa10-controller-emulator --can vcan0 [--state-file F] [--cycle-us N]
// Runs until SIGINT/SIGTERM; then writes its final state (key=value lines) to --state-file.
#include "pa10/vcan/controller_emulator.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <fstream>

#include <sys/mman.h>

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"PA10 servo controller emulator: speaks the pa10cal CAN protocol (docs/can-protocol.md) on a SocketCAN interface."};
  std::string can = "vcan0", state_file;
  int cycle_us = 2000;
  app.add_option("--can", can, "SocketCAN interface")->capture_default_str();
  app.add_option("--cycle-us", cycle_us, "Controller cycle (2000 on the PA10; longer only for slow test kernels)")
      ->check(CLI::Range(500, 100000))
      ->capture_default_str();
  app.add_option("--state-file", state_file, "Write the final state here on exit");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    auto bus = pa10::drivers::open_socketcan(can);
    pa10::vcan::EmulatorOptions cfg;
    cfg.lower_rad = pa10::Vector7d::Constant(-2.5);
    cfg.upper_rad = pa10::Vector7d::Constant(2.5);
    cfg.set_cycle(std::chrono::microseconds(cycle_us));
    pa10::vcan::ControllerEmulator emu(*bus, cfg);
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) std::fprintf(stderr, "pa10-controller-emulator: mlockall failed (not fatal)\n");
    std::printf("pa10-controller-emulator: serving on %s\n", can.c_str());
    std::fflush(stdout);
    emu.run(g_stop);
    const auto s = emu.snapshot();
    if (!state_file.empty()) {
      std::ofstream f(state_file);
      f << "state=" << pa10::fw::to_string(s.state) << "\nbrake=" << (s.brake_engaged ? 1 : 0)
        << "\nlast_error=" << pa10::fw::to_string(s.last_error) << "\nsyncs=" << s.syncs << "\ncommands=" << s.commands
        << "\nwatchdog_trips=" << s.watchdog_trips << "\nlast_command_ns=" << s.last_command_time.count()
        << "\nbrake_ns=" << s.brake_time.count() << "\nwatchdog_reaction_us="
        << (s.watchdog_trips ? (s.brake_time - s.last_command_time).count() / 1000 : -1) << "\nspeed_rad_s=" << s.v_rad_s.norm()
        << "\nmax_tick_gap_us=" << s.max_tick_gap.count() / 1000
        << "\n";
    }
    std::printf("pa10-controller-emulator: stopped in %s (last error %s)\n", std::string(pa10::fw::to_string(s.state)).c_str(),
                std::string(pa10::fw::to_string(s.last_error)).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pa10-controller-emulator: %s\n", e.what());
    return 2;
  }
  return 0;
}
