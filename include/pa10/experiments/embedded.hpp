#pragma once
// The embedded default ("--can loopback", pa10cal only; pa10rt links none of this): the
// controller emulator on an in-process CAN bus and the tracker emulator on 127.0.0.1 TCP, both
// answering from one digital twin, so that the campaign, the real-time loop and the demo run on
// any machine.
//
// Time: by default the bus and the emulated controller run on simulated time, in lockstep with
// the driver (vcan/sim.hpp): deterministic, the protocol's own limits (3 cycles), whatever the
// machine's scheduling. `--clock wall` runs the emulator on its own thread against the wall
// clock instead; this machine is not a real-time one (a plain 2 ms sleep loop here sees 14-16 ms
// stalls), so that mode widens the driver's and the emulator's timing limits to
// `wall_timing_cycles`.
#include "pa10/compensator/names.hpp"
#include "pa10/compensator/robot.hpp"
#include "pa10/drivers/can_bus.hpp"
#include "pa10/runtime/session.hpp"
#include "pa10/vcan/controller_emulator.hpp"
#include "pa10/vcan/sim.hpp"
#include "pa10/vcan/simulated_arm.hpp"
#include "pa10/vcan/tracker_emulator.hpp"
#include "pa10/vcan/twin.hpp"

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace pa10::experiments {

/// Which arm stands in for the hardware: kPa10Can (the PA10 controller emulator on an in-process
/// CAN bus: the PA10's 7-axis protocol), kSimulated (vcan::SimulatedArm, any description,
/// simulated time only), or kAuto: pa10-can where the description names that driver
/// (`driver: pa10-can`, never the joint count), else simulated.
enum class EmbeddedArmKind { kAuto, kPa10Can, kSimulated };
const EnumNames<EmbeddedArmKind>& embedded_arm_names();
/// The arm `kind` gives for `robot` (kAuto resolved; the others as they are).
EmbeddedArmKind resolve(EmbeddedArmKind kind, const RobotDescription& robot);

struct EmbeddedOptions {
  std::string twin_path;   ///< the emulators' digital twin
  unsigned seed = 1;       ///< tracker noise
  bool wall_clock = false; ///< the emulator on its own thread, real time (see above)
  /// Timing tolerance of the wall-clock mode in cycles (watchdog, missed and late feedback).
  int wall_timing_cycles = 25;
  /// Simulated time: 1 = never ahead of the wall clock (the CLI's default: a run takes as long as
  /// on the arm), 0 = as fast as it computes (the tests).
  double sim_pace = 1.0;
  /// The twin's errors on the run's own robot instead of the twin file's (`demo --robot`): the
  /// twin's magnitudes, drawn for this chain from the twin's seed.
  bool twin_of_robot = false;
  EmbeddedArmKind arm = EmbeddedArmKind::kAuto;  ///< which arm stands in for the hardware
  /// The tool on the flange (the campaign's --tool): the twin carries it, its nests and probe
  /// deviating by the twin's tool_sigma_m / probe_sigma_rad. Empty: the twin file's tool.
  std::optional<io::Tool> tool;
};

class EmbeddedArm {
 public:
  /// The emulated joints allow twice the run's velocity bound and four times its acceleration
  /// bound; the tracker emulator is started when `need_tracker` and no --tracker is given.
  EmbeddedArm(const RobotDescription& robot, const runtime::RunOptions& run, const EmbeddedOptions& e, bool need_tracker);
  ~EmbeddedArm();
  EmbeddedArm(const EmbeddedArm&) = delete;
  EmbeddedArm& operator=(const EmbeddedArm&) = delete;
  const runtime::ArmLink& link() const { return link_; }
  /// The PA10 controller emulator (arm "pa10-can"; throws pa10::Error for the simulated arm).
  vcan::ControllerEmulator& controller();
  /// The simulated arm's plant (arm "simulated", else null).
  vcan::SimulatedPlant* plant() { return plant_.get(); }
  /// The joints the arm really stands at (either arm).
  JointVector true_joints();
  vcan::TrackerEmulator* tracker() { return tracker_.get(); }
  const vcan::DigitalTwin& twin() const { return *twin_; }
  /// The simulated bus and clock (simulated time only, else null).
  vcan::SimCanHub* sim_hub() { return sim_hub_.get(); }
  vcan::SimClock* sim_clock() { return clock_.get(); }

 private:
  std::unique_ptr<vcan::DigitalTwin> twin_;
  // Simulated time.
  std::unique_ptr<vcan::SimClock> clock_;
  std::unique_ptr<vcan::SimCanHub> sim_hub_;
  std::unique_ptr<vcan::SimulatedController> sim_ctrl_;
  std::unique_ptr<vcan::SimulatedPlant> plant_;
  // Wall clock.
  std::shared_ptr<drivers::LoopbackHub> hub_;
  std::unique_ptr<drivers::CanBus> ctrl_bus_;
  std::unique_ptr<vcan::ControllerEmulator> ctrl_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  // Both.
  std::unique_ptr<drivers::CanBus> drv_bus_;
  std::unique_ptr<vcan::VisitScatter> scatter_;  ///< before the tracker, which uses it
  std::unique_ptr<vcan::TrackerEmulator> tracker_;
  runtime::ArmLink link_;
};

/// The link of a run, as --can picks it: "loopback" is the embedded arm, anything else a
/// SocketCAN interface with the given tracker address.
struct Connection {
  std::unique_ptr<EmbeddedArm> embedded;
  runtime::SocketCanLink socketcan;
  runtime::ArmLink link;
};
Connection connect(const RobotDescription& robot, const runtime::RunOptions& run, const EmbeddedOptions& e, bool need_tracker);

}  // namespace pa10::experiments
