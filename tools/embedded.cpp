#include "embedded.hpp"

#include "pa10/calib/robot_io.hpp"
#include "realtime.hpp"

namespace pa10::tools {

EmbeddedSystem::EmbeddedSystem(const RobotDescription& robot, const EmbeddedOptions& o) {
  const auto cfg = vcan::load_twin_config(o.twin_path);
  twin_ = std::make_unique<vcan::DigitalTwin>(calib::load_robot_yaml(cfg.robot_path), cfg);
  hub_ = drivers::LoopbackHub::create();
  ctrl_bus_ = hub_->endpoint("controller");
  drv_bus_ = hub_->endpoint("driver");
  vcan::EmulatorConfig ec;
  ec.lower_rad = robot.lower_limits();
  ec.upper_rad = robot.upper_limits();
  ec.initial_rad = robot.reference_posture_rad;
  ec.max_velocity_rad_s = o.max_velocity_rad_s;
  ec.max_acceleration_rad_s2 = o.max_acceleration_rad_s2;
  ec.watchdog_cycles = o.watchdog_cycles;
  ctrl_ = std::make_unique<vcan::ControllerEmulator>(*ctrl_bus_, ec);
  thread_ = std::thread([this] {
    // The emulated controller stands for its own hardware: highest priority when allowed.
    const RealtimeScope realtime(30);
    ctrl_->run(stop_);
  });
  if (o.tracker) {
    vcan::TrackerEmulatorConfig tc;
    tc.position_m = [this] { return twin_->true_position(ctrl_->snapshot().q_rad); };
    tc.reading = [this](const Vector3d& p, std::mt19937_64& rng) { return twin_->tracker_reading(p, rng); };
    tc.seed = o.seed;
    tracker_ = std::make_unique<vcan::TrackerEmulator>(tc);
    tracker_address_ = "tcp://127.0.0.1:" + std::to_string(tracker_->start_tcp(0));
  }
}

EmbeddedSystem::~EmbeddedSystem() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (tracker_) tracker_->stop();
}

std::unique_ptr<drivers::CanBus> EmbeddedSystem::driver_bus() { return std::move(drv_bus_); }

drivers::DriverConfig run_driver_config(const RobotDescription& robot, const std::string& can, int cycle_us,
                                        int embedded_timing_cycles) {
  drivers::DriverConfig c;
  c.lower_rad = robot.lower_limits();
  c.upper_rad = robot.upper_limits();
  if (can == "loopback") {
    c.max_missed = embedded_timing_cycles;
    c.max_feedback_age = embedded_timing_cycles;
  } else {
    c.set_cycle(std::chrono::microseconds(cycle_us));
  }
  return c;
}

RunConnections connect_run(const RobotDescription& robot, const std::string& can, const std::string& tracker,
                           const std::string& twin_path, unsigned seed, double max_velocity_rad_s, double max_acceleration_rad_s2,
                           int embedded_timing_cycles, bool need_tracker) {
  RunConnections c;
  c.tracker = tracker;
  if (can != "loopback") {
    c.bus = drivers::open_socketcan(can);
    return c;
  }
  EmbeddedOptions eo;
  eo.twin_path = twin_path;
  eo.seed = seed;
  eo.max_velocity_rad_s = 2 * max_velocity_rad_s;
  eo.max_acceleration_rad_s2 = 4 * max_acceleration_rad_s2;
  eo.watchdog_cycles = embedded_timing_cycles;
  eo.tracker = need_tracker && tracker.empty();
  c.embedded = std::make_unique<EmbeddedSystem>(robot, eo);
  c.bus = c.embedded->driver_bus();
  if (c.tracker.empty()) c.tracker = c.embedded->tracker_address();
  return c;
}

}  // namespace pa10::tools
