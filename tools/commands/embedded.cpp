// pa10cal's embedded default for the commands that move the arm (pa10rt links none of this):
// the --twin/--seed/--clock options and the connector that picks the embedded arm or SocketCAN;
// `pa10cal run`, `campaign`, `demo`.
#include "commands.hpp"
#include "pa10/experiments/embedded.hpp"

#include <memory>

namespace pa10::tools {
using namespace experiments;
using namespace runtime;

void add_embedded_options(CLI::App& cmd, EmbeddedOptions& e) {
  cmd.add_option("--twin", e.twin_path, "Digital twin of the embedded emulators (--can loopback)")->capture_default_str();
  cmd.add_option("--seed", e.seed, "Tracker noise seed of the embedded emulator")->capture_default_str();
  cmd.add_option("--sim-pace", e.sim_pace,
                 "Simulated time against the wall clock: 1 = as fast as the arm would move, 0 = as fast as it computes "
                 "(the same run, sooner)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  add_enum_option(cmd, "--arm", e.arm, experiments::embedded_arm_names(),
                  "Embedded arm: pa10-can (the PA10 controller emulator on an in-process CAN bus, 7 joints), simulated (any "
                  "description, no bus), auto (pa10-can where the description says `driver: pa10-can`, else simulated)");
  cmd.add_option("--clock", e.wall_clock,
                 "Embedded arm's time: sim = simulated, in lockstep with the driver (deterministic, the protocol's 3-cycle "
                 "limits); wall = the wall clock, the emulator on its own thread (timing limits widened to 25 cycles)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, bool>{{"sim", false}, {"wall", true}}, CLI::ignore_case))
      ->option_text("sim|wall (default sim)");
}

Connector embedded_connector(const std::shared_ptr<EmbeddedOptions>& e) {
  return [e](const RobotDescription& robot, const RunOptions& o, bool need_tracker) {
    auto c = std::make_shared<Connection>(connect(robot, o, *e, need_tracker));
    return std::shared_ptr<ArmLink>(c, &c->link);
  };
}

RunCommandContext embedded_run_context() {
  auto e = std::make_shared<EmbeddedOptions>();
  e->twin_path = shipped_twin();
  RunCommandContext ctx;
  ctx.default_can = "loopback";
  ctx.can_help = "loopback (the embedded emulators), vcan0, can0, …";
  ctx.add_options = [e](CLI::App& cmd) { add_embedded_options(cmd, *e); };
  ctx.connect = embedded_connector(e);
  return ctx;
}

}  // namespace pa10::tools
