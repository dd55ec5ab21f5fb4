// Round-trip time of one stationary measurement (StartMeasurement -> reply + result) between the
// client and the emulator, over loopback TCP and over a pty (a program, not a test).
#include "pa10/compensator/stats.hpp"
#include "pa10/drivers/tracker_client.hpp"
#include "pa10/vcan/tracker_emulator.hpp"

#include <cstdio>

using namespace pa10;

int main() {
  vcan::TrackerEmulatorOptions cfg;
  cfg.position_m = [] { return Vector3d(1.5, 0.2, -0.3); };
  vcan::TrackerEmulator emu(cfg);
  const int port = emu.start_tcp(0);
  const std::string pty = emu.start_serial();
  std::printf("pa10cal tracker benchmark: one measurement round trip (microseconds)\n%-10s %9s %9s %9s %7s\n", "transport",
              "median", "p99", "max", "n");
  for (const std::string addr : {"tcp://127.0.0.1:" + std::to_string(port), "serial:" + pty}) {
    drivers::TrackerClientOptions c;
    c.address = addr;
    drivers::TrackerClient client(c);
    client.connect();
    std::vector<double> t;
    for (int i = 0; i < 2200; ++i) {
      const auto a = std::chrono::steady_clock::now();
      (void)client.measure_once();
      if (i >= 200) t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
    }
    const auto s = summarize(t);
    std::printf("%-10s %9.1f %9.1f %9.1f %7zu\n", addr.substr(0, addr.find(':')).c_str(), s.median, s.p99, s.max, s.n);
  }
  emu.stop();
  return 0;
}
