#include "pa10/experiments/embedded.hpp"

#include "pa10/io/robot_io.hpp"
#include "pa10/runtime/realtime.hpp"
#include "pa10/compensator/errors.hpp"

namespace pa10::experiments {

const EnumNames<EmbeddedArmKind>& embedded_arm_names() {
  static const EnumNames<EmbeddedArmKind> t{
      "embedded arm", {{"auto", EmbeddedArmKind::kAuto}, {"pa10-can", EmbeddedArmKind::kPa10Can}, {"simulated", EmbeddedArmKind::kSimulated}}};
  return t;
}

EmbeddedArmKind resolve(EmbeddedArmKind kind, const RobotDescription& robot) {
  if (kind != EmbeddedArmKind::kAuto) return kind;
  return robot.pa10_can() ? EmbeddedArmKind::kPa10Can : EmbeddedArmKind::kSimulated;
}

EmbeddedArm::EmbeddedArm(const RobotDescription& robot, const runtime::RunOptions& run, const EmbeddedOptions& e, bool need_tracker) {
  auto cfg = vcan::load_twin_config(e.twin_path);
  if (e.tool) cfg.tool = *e.tool;  // the campaign's tool, with the twin's own deviations
  if (e.twin_of_robot) {
    twin_ = std::make_unique<vcan::DigitalTwin>(robot, vcan::for_robot(cfg, robot));  // the file's magnitudes on this chain
  } else {
    twin_ = std::make_unique<vcan::DigitalTwin>(io::load_robot_yaml(cfg.robot_path), cfg);
  }
  if (twin_->nominal().joint_count() != robot.joint_count()) {
    throw Error("embedded arm: the twin's robot " + twin_->nominal().name + " has " + std::to_string(twin_->nominal().joint_count()) +
                " joints, the run's " + robot.name + " " + std::to_string(robot.joint_count()));
  }
  const bool simulated = resolve(e.arm, robot) == EmbeddedArmKind::kSimulated;
  if (simulated && e.wall_clock) throw Error("embedded arm: the simulated arm of " + robot.name + " runs on simulated time only (--clock sim)");
  if (!e.wall_clock) {  // simulated time, either arm
    clock_ = std::make_unique<vcan::SimClock>();
    clock_->set_pace(e.sim_pace);
    link_.clock = clock_.get();
    link_.simulated = true;
  }
  if (simulated) {
    vcan::SimulatedArmOptions so;
    so.name = "simulated " + robot.name + " (" + std::to_string(robot.joint_count()) + " joints)";
    so.lower = robot.lower_limits();
    so.upper = robot.upper_limits();
    so.initial = robot.reference_posture_rad;
    so.max_velocity = 2 * run.max_velocity_rad_s;
    so.max_acceleration = 4 * run.max_acceleration_rad_s2;
    so.cycle_period = std::chrono::microseconds(fw::kCycleUs);
    so.max_step = link_.driver.max_step_rad;  // the PA10 driver's bound at the same cycle (5 rad/s)
    so.resolution = fw::to_rad(1);            // the PA10's encoder step
    plant_ = std::make_unique<vcan::SimulatedPlant>(*clock_, so);
    link_.make_arm = [this] { return std::make_unique<vcan::SimulatedArm>(*plant_); };
    link_.joints = robot.joint_count();
  } else {
    vcan::EmulatorOptions ec;
    ec.lower_rad = robot.lower_limits();
    ec.upper_rad = robot.upper_limits();
    ec.initial_rad = robot.reference_posture_rad;
    ec.max_velocity_rad_s = 2 * run.max_velocity_rad_s;
    ec.max_acceleration_rad_s2 = 4 * run.max_acceleration_rad_s2;
    link_.driver = runtime::driver_config(robot, fw::kCycleUs);  // the embedded arm always runs the PA10's cycle
    link_.joints = robot.joint_count();
    if (e.wall_clock) {
      ec.watchdog_cycles = e.wall_timing_cycles;
      link_.driver.max_missed = e.wall_timing_cycles;
      link_.driver.max_feedback_age = e.wall_timing_cycles;
      hub_ = drivers::LoopbackHub::create();
      ctrl_bus_ = hub_->endpoint("controller");
      drv_bus_ = hub_->endpoint("driver");
      ctrl_ = std::make_unique<vcan::ControllerEmulator>(*ctrl_bus_, ec);
      thread_ = std::thread([this] {
        // The emulated controller stands for its own hardware: highest priority when allowed.
        const runtime::RealtimeScope realtime(30);
        ctrl_->run(stop_);
      });
    } else {
      sim_hub_ = std::make_unique<vcan::SimCanHub>(*clock_);
      sim_ctrl_ = std::make_unique<vcan::SimulatedController>(*sim_hub_, ec);
      drv_bus_ = sim_hub_->endpoint("driver");
    }
    link_.bus = drv_bus_.get();
  }
  link_.tracker = run.tracker;
  if (need_tracker && run.tracker.empty()) {
    scatter_ = std::make_unique<vcan::VisitScatter>(*twin_, vcan::scatter_seed(e.seed));
    const vcan::TrackerEmulatorOptions tc = vcan::twin_tracker_options(*twin_, *scatter_, [this] { return true_joints(); }, e.seed);
    tracker_ = std::make_unique<vcan::TrackerEmulator>(tc);
    link_.tracker = "tcp://127.0.0.1:" + std::to_string(tracker_->start_tcp(0));
  }
}

vcan::ControllerEmulator& EmbeddedArm::controller() {
  if (sim_ctrl_) return sim_ctrl_->emulator();
  if (ctrl_) return *ctrl_;
  throw Error("embedded arm: the simulated arm has no PA10 controller emulator");
}

JointVector EmbeddedArm::true_joints() {
  if (plant_) return plant_->true_position();
  return controller().snapshot().q_rad;
}

EmbeddedArm::~EmbeddedArm() {
  if (tracker_) tracker_->stop();
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

Connection connect(const RobotDescription& robot, const runtime::RunOptions& run, const EmbeddedOptions& e, bool need_tracker) {
  Connection c;
  if (run.can == "loopback") {
    c.embedded = std::make_unique<EmbeddedArm>(robot, run, e, need_tracker);
    c.link = c.embedded->link();
  } else {
    c.socketcan = runtime::open_socketcan_link(robot, run);
    c.link = c.socketcan.link;
  }
  return c;
}

}  // namespace pa10::experiments
