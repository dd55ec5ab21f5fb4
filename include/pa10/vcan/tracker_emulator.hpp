#pragma once
/// @file tracker_emulator.hpp
/// SMART310 emulator: serves the emScon TCP subset on 127.0.0.1 (port 0 = ephemeral) and the
/// ASCII serial protocol on a pty; answers with the true reflector position from a callback
/// (the digital twin at the arm's current joints) plus tracker noise; fault injection.
#include "pa10/compensator/parameters.hpp"
#include "pa10/drivers/tracker_protocol.hpp"

#include <atomic>
#include <functional>
#include <mutex>
#include <random>
#include <string>
#include <thread>

namespace pa10::vcan {

enum class TrackerFault : int {
  kNone = 0,
  kBeamBreak,     ///< the next `count` measurements fail with "beam broken"
  kNoReflector,   ///< the next `count` measurements fail with "no reflector"
  kDisconnect,    ///< close the connection instead of answering the next request
  kSlowReply,     ///< the next `count` replies come `param` ms late
  kGarbage,       ///< the next reply is preceded by `param` random bytes
  kUnknownPacket, ///< the next reply is preceded by a packet of an unknown type
};

struct TrackerEmulatorOptions {
  /// True reflector position in the tracker frame [m] (called per measurement).
  std::function<Vector3d()> position_m;
  /// Noise: returns a reading of a true position (e.g. DigitalTwin::tracker_reading).
  std::function<Vector3d(const Vector3d&, std::mt19937_64&)> reading;
  unsigned seed = 1;
  double repeatability_ppm = 5.0;  ///< reported standard deviations
};

class TrackerEmulator {
 public:
  explicit TrackerEmulator(TrackerEmulatorOptions cfg);
  ~TrackerEmulator();
  /// Listen on 127.0.0.1:`port` (0: ephemeral); returns the port.
  int start_tcp(int port = 0);
  /// Open a pty; returns the slave's path (the client opens it as a serial port).
  std::string start_serial();
  void stop();
  void inject(TrackerFault f, int count = 1, int param = 0);
  long measurements() const { return measurements_.load(); }

 private:
  void serve_tcp();
  void serve_serial();
  /// The replies to one request (the emulator's logic, shared by both transports).
  std::vector<tracker::Reply> handle(const tracker::Request& r, bool& disconnect, int& delay_ms,
                                              int& garbage, bool& unknown);
  TrackerEmulatorOptions cfg_;
  std::mt19937_64 rng_;
  std::mutex m_;
  std::atomic<bool> stop_{false};
  int listen_fd_ = -1, pty_master_ = -1;
  std::thread tcp_thread_, serial_thread_;
  TrackerFault fault_ = TrackerFault::kNone;
  int fault_count_ = 0, fault_param_ = 0;
  std::atomic<long> measurements_{0};
  bool initialized_ = false;
};

}  // namespace pa10::vcan
