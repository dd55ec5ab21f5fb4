#pragma once
// The embedded default ("--can loopback"): the controller emulator on an in-process CAN bus and
// the tracker emulator on 127.0.0.1 TCP, both answering from one digital twin. Used by the
// campaign, the real-time loop and the demo so that they run on any machine.
#include "pa10/compensator/robot.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/drivers/pa10_driver.hpp"
#include "pa10/vcan/controller_emulator.hpp"
#include "pa10/vcan/tracker_emulator.hpp"
#include "pa10/vcan/twin.hpp"

#include <atomic>
#include <memory>
#include <string>
#include <thread>

namespace pa10::tools {

struct EmbeddedOptions {
  std::string twin_path;
  unsigned seed = 1;             ///< tracker noise
  double max_velocity_rad_s = 2.0, max_acceleration_rad_s2 = 20.0;  ///< the emulated joints
  int watchdog_cycles = 3;
  bool tracker = true;           ///< start the tracker emulator
};

class EmbeddedSystem {
 public:
  EmbeddedSystem(const RobotDescription& robot, const EmbeddedOptions& o);
  ~EmbeddedSystem();
  EmbeddedSystem(const EmbeddedSystem&) = delete;
  EmbeddedSystem& operator=(const EmbeddedSystem&) = delete;
  /// The driver's end of the in-process bus (call once).
  std::unique_ptr<drivers::CanBus> driver_bus();
  /// "tcp://127.0.0.1:PORT" of the tracker emulator (empty without one).
  const std::string& tracker_address() const { return tracker_address_; }
  vcan::ControllerEmulator& controller() { return *ctrl_; }
  vcan::TrackerEmulator* tracker() { return tracker_.get(); }
  const vcan::DigitalTwin& twin() const { return *twin_; }

 private:
  std::unique_ptr<vcan::DigitalTwin> twin_;
  std::shared_ptr<drivers::LoopbackHub> hub_;
  std::unique_ptr<drivers::CanBus> ctrl_bus_, drv_bus_;
  std::unique_ptr<vcan::ControllerEmulator> ctrl_;
  std::unique_ptr<vcan::TrackerEmulator> tracker_;
  std::string tracker_address_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// The driver settings of a run: the robot's joint limits; on "loopback" the embedded timing slack
/// (in cycles) and the 2 ms cycle, over SocketCAN the driver's own limits and `cycle_us`.
drivers::DriverConfig run_driver_config(const RobotDescription& robot, const std::string& can, int cycle_us,
                                        int embedded_timing_cycles);

/// The bus and the tracker address of a run. For "loopback": an EmbeddedSystem whose emulated
/// joints allow twice the run's velocity bound and four times its acceleration bound, and whose
/// tracker emulator is started when `need_tracker` and no address is given. Otherwise a
/// SocketCAN bus on `can` and the given tracker address.
struct RunConnections {
  std::unique_ptr<EmbeddedSystem> embedded;  // declared first: outlives the bus
  std::unique_ptr<drivers::CanBus> bus;
  std::string tracker;
};
RunConnections connect_run(const RobotDescription& robot, const std::string& can, const std::string& tracker,
                           const std::string& twin_path, unsigned seed, double max_velocity_rad_s, double max_acceleration_rad_s2,
                           int embedded_timing_cycles, bool need_tracker);

}  // namespace pa10::tools
