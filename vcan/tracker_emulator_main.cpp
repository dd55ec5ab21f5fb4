// pa10-tracker-emulator: the SMART310 emulator as a process. Serves TCP on 127.0.0.1 (port 0 ->
// the chosen port is printed) and/or the serial protocol on a pty (its path is printed). The
// reflector follows the digital twin at the joints read from the controller emulator's feedback
// on a CAN bus (--can, listening only), or stays at the twin's reference posture.
#include "pa10/io/robot_io.hpp"
#include "pa10/io/tool_io.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/vcan/tracker_emulator.hpp"
#include "pa10/vcan/twin.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <mutex>

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"SMART310 laser tracker emulator (emScon TCP subset and ASCII serial; docs/tracker-protocol.md)."};
  std::string twin_path = [] {
    try {
      return pa10::io::shipped_data_dir() + "/twins/default.yaml";
    } catch (const std::exception&) {
      return std::string("twins/default.yaml");
    }
  }(),
              can;
  int port = 0;
  bool serial = false;
  unsigned seed = 1;
  app.add_option("--twin", twin_path, "Digital twin file")->capture_default_str();
  app.add_option("--port", port, "TCP port on 127.0.0.1 (0: ephemeral)")->capture_default_str();
  app.add_flag("--serial", serial, "Also serve the serial protocol on a pty");
  app.add_option("--can", can, "Learn the joint angles from the controller's feedback on this SocketCAN interface");
  app.add_option("--seed", seed, "Noise seed")->capture_default_str();
  std::string tool_path;
  app.add_option("--tool", tool_path, "Tool file (further reflectors, a 6-DoF probe) the twin carries, with its own deviations");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    auto cfg = pa10::vcan::load_twin_config(twin_path);
    if (!tool_path.empty()) cfg.tool = pa10::io::load_tool_yaml(tool_path);
    const pa10::vcan::DigitalTwin twin(pa10::io::load_robot_yaml(cfg.robot_path), cfg);
    std::mutex m;
    pa10::JointVector q = twin.nominal().reference_posture_rad;
    pa10::vcan::VisitScatter scatter(twin, pa10::vcan::scatter_seed(seed));
    const auto tc = pa10::vcan::twin_tracker_options(twin, scatter, [&] {
      std::lock_guard<std::mutex> l(m);
      return pa10::JointVector(q);
    }, seed);
    pa10::vcan::TrackerEmulator emu(tc);
    std::printf("pa10-tracker-emulator: tcp 127.0.0.1:%d\n", emu.start_tcp(port));
    if (serial) std::printf("pa10-tracker-emulator: serial %s\n", emu.start_serial().c_str());
    std::fflush(stdout);
    std::unique_ptr<pa10::drivers::CanBus> bus;
    if (!can.empty()) bus = pa10::drivers::open_socketcan(can);
    while (!g_stop) {
      if (!bus) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      auto r = bus->receive(std::chrono::milliseconds(50));
      if (!r || r->error_frame) continue;
      const auto& f = r->frame;
      if (f.dlc != 8) continue;
      if (f.id == pa10::fw::kIdFaultInject && f.data[0] >= pa10::fw::kInjectTrackerBase) {
        // Test hook on the bus (docs/can-protocol.md): kind - 0x80, count u16, param u16.
        emu.inject(static_cast<pa10::vcan::TrackerFault>(f.data[0] - pa10::fw::kInjectTrackerBase), f.data[1] | (f.data[2] << 8),
                   f.data[3] | (f.data[4] << 8));
        continue;
      }
      std::lock_guard<std::mutex> l(m);
      if (f.id == pa10::fw::kIdTpdo1 || f.id == pa10::fw::kIdTpdo2) {
        const auto p = pa10::fw::decode_positions(f);
        for (int i = 0; i < 3; ++i) q[(f.id == pa10::fw::kIdTpdo1 ? 0 : 3) + i] = pa10::fw::to_rad(p.counts[i]);
      } else if (f.id == pa10::fw::kIdTpdo3) {
        q[6] = pa10::fw::to_rad(pa10::fw::decode_status(f).joint7_counts);
      }
    }
    emu.stop();
    std::printf("pa10-tracker-emulator: %ld measurements served\n", emu.measurements());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pa10-tracker-emulator: %s\n", e.what());
    return 2;
  }
  return 0;
}
