#pragma once
/// @file tracker_emulator.hpp
/// SMART310 emulator: serves the emScon TCP subset on 127.0.0.1 (port 0 = ephemeral) and the
/// ASCII serial protocol on a pty; answers with the true reflector position from a callback
/// (the digital twin at the arm's current joints) plus tracker noise; fault injection.
///
/// Several reflectors: the beam follows one of them (at first the chain's own, smr 0);
/// PointLaser locks it on the reflector nearest to the pointed place within the capture radius,
/// or on none ("no reflector" until pointed again). A 6-DoF probe (when `orientation` is set)
/// is measured in ES_MM_6DStationary mode: a ProbeStationaryResultT of the reflector smr 0.
#include "pa10/compensator/parameters.hpp"
#include "pa10/drivers/tracker_protocol.hpp"
#include "pa10/vcan/twin.hpp"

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
  double repeatability_ppm = 5.0;  ///< reported standard deviations (when `sigma` is not set)
  /// The reported 1 sigma per tracker axis of a reading at a true position [m]; empty:
  /// repeatability_ppm of the range.
  std::function<Vector3d(const Vector3d&)> sigma;
  /// Further reflectors on the tool: their ids (>= 1) and true positions [m].
  std::vector<int> nest_ids;
  std::function<Vector3d(int)> nest_position_m;
  /// The probe's true orientation R_tracker_probe; empty: no probe (6-DoF mode refused).
  std::function<Matrix3d()> orientation;
  std::function<Matrix3d(const Matrix3d&, std::mt19937_64&)> orientation_reading;
  std::function<double()> orientation_sigma_rad;  ///< reported, per axis
  /// PointLaser locks on a reflector within this distance of the pointed place [m].
  double capture_radius_m = 0.025;
};

/// The emulator's view of a digital twin: the reflectors of its tool (and its probe) where the
/// twin has them at the arm's true joints `joints()`, plus this stop's positioning scatter and
/// its noise, reported per reading (`scatter` must outlive the emulator).
TrackerEmulatorOptions twin_tracker_options(const DigitalTwin& twin, VisitScatter& scatter, std::function<JointVector()> joints,
                                            unsigned seed);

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
  /// The reflector the beam follows (-1: none).
  int locked() const;

 private:
  void serve_tcp();
  void serve_serial();
  /// The replies to one request (the emulator's logic, shared by both transports).
  std::vector<tracker::Reply> handle(const tracker::Request& r, bool& disconnect, int& delay_ms,
                                              int& garbage, bool& unknown);
  TrackerEmulatorOptions cfg_;
  std::mt19937_64 rng_;
  mutable std::mutex m_;
  std::atomic<bool> stop_{false};
  int listen_fd_ = -1, pty_master_ = -1;
  std::thread tcp_thread_, serial_thread_;
  TrackerFault fault_ = TrackerFault::kNone;
  int fault_count_ = 0, fault_param_ = 0;
  std::atomic<long> measurements_{0};
  bool initialized_ = false;
  tracker::MeasMode mode_ = tracker::kMmStationary;
  int locked_ = 0;
};

}  // namespace pa10::vcan
