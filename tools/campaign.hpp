#pragma once
// Measurement campaigns: drive the arm over CAN through joint configurations, settle, measure
// with the tracker, append + fsync each row; resumable. Embedded mode ("loopback") runs the
// controller emulator and the tracker emulator (127.0.0.1 TCP) inside the process.
#include "pa10/calib/csv.hpp"
#include "pa10/compensator/errors.hpp"
#include "pa10/compensator/robot.hpp"
#include "pa10/drivers/pa10_driver.hpp"

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace pa10::tools {

struct CampaignOptions {
  std::string can = "loopback";   ///< "loopback" (embedded emulators) or a SocketCAN interface
  std::string tracker;            ///< "tcp://…" / "serial:…"; empty with loopback: embedded emulator
  std::string twin_path;          ///< the embedded emulators' digital twin
  unsigned seed = 1;
  double max_velocity_rad_s = 1.0, max_acceleration_rad_s2 = 5.0;
  double settle_rad = 2e-5;       ///< |feedback - target| per joint to count as settled
  int settle_cycles = 10;         ///< ... for this many cycles
  int readings = 3;               ///< tracker readings averaged per point
  double max_spread_m = 50e-6;
  int retries = 3;
  bool quiet = false;
  /// Timing tolerance of the *embedded* (loopback) mode, in 2 ms cycles, for the emulator's
  /// watchdog and the driver's missed/late-feedback limits. The real controller uses 3; this
  /// machine is not a real-time one (a plain 2 ms sleep loop here sees 14-16 ms stalls), so the
  /// in-process demo would otherwise fault every few tens of seconds. With a SocketCAN bus the
  /// driver keeps its own defaults (3).
  int embedded_timing_cycles = 25;
  /// Bus cycle over SocketCAN (2000 us on the PA10; longer only for slow test kernels such as
  /// user-mode Linux, docs/can-protocol.md). The embedded mode always runs 2 ms.
  int cycle_us = 2000;
  /// When set: true while the arm is enabled and streamed (after bring-up, before the hold and
  /// servo-off), for fault injectors that must hit a moving arm.
  std::atomic<bool>* streaming = nullptr;
};

/// The arm faulted during a campaign (it has been held and switched off): which driver fault.
class ArmFaulted : public Error {
 public:
  ArmFaulted(drivers::DriverFault f, const std::string& msg) : Error(msg), fault_(f) {}
  drivers::DriverFault fault() const { return fault_; }

 private:
  drivers::DriverFault fault_;
};

struct CampaignPoint {
  int id = 0;
  Vector7d q_rad;  ///< commanded joints
};

struct CampaignResult {
  int measured = 0, skipped = 0, failed = 0;
  bool interrupted = false;
  std::vector<calib::Measurement> rows;  ///< this run's rows (joints from feedback)
  double seconds = 0;
};

/// Drive through `points`, appending to `out_csv` (columns point_id, q1_rad..q7_rad, x_mm..z_mm;
/// joints as the controller reports them). With `resume`, ids already in the file are skipped;
/// without it an existing file is an error. `stop` interrupts safely (arm held, servo off).
CampaignResult run_campaign(const RobotDescription& robot, const std::vector<CampaignPoint>& points,
                            const std::string& out_csv, bool resume, const CampaignOptions& o,
                            const std::atomic<bool>& stop);

}  // namespace pa10::tools
