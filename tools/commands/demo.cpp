// pa10cal demo: the one-command demo on the embedded default (experiments::run_demo).
#include "commands.hpp"
#include "pa10/experiments/demo.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

namespace {
/// The demo's reflector off the last joint's axis where the description puts it on it [m]: an
/// SMR glued on a flange's rim (docs/own-arm.md).
constexpr double kDemoReflectorOffsetM = 0.05;
}  // namespace

CLI::App* add_demo(CLI::App& app, Action& run) {
  struct Opts {
    experiments::DemoOptions d;
    RobotSource robot;
  };
  auto o = std::make_shared<Opts>();
  o->d.embedded.twin_path = shipped_twin();
  auto* demo = app.add_subcommand(
      "demo",
      "The one-command demo on the embedded default: campaign on the 100 grid points (controller and tracker emulators "
      "in-process, CAN loopback, tracker on 127.0.0.1 TCP) -> calibration with every method -> Trials 1-3 executed on the "
      "emulated arm with each method's compensation and measured by the emulated tracker -> the Table II equivalent and a "
      "report folder (index.html with plots).");
  demo->add_option("--out-dir", o->d.report_dir, "Folder of the report (index.html), its figures and data")->capture_default_str();
  add_robot_options(*demo, o->robot,
                    "The demo's arm, any serial arm (default: the twin's robot, the PA10-7C); the twin's errors are applied to it");
  demo->add_option("--iso-cycles", o->d.iso_cycles,
                   "ISO 9283 cycles measured before and after the shipped compensation (0: skip; the standard asks for 30, "
                   "`pa10cal iso9283` runs those)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  add_run_options(*demo, o->d.campaign.run,
                  "loopback (the embedded emulators), or a SocketCAN interface with pa10-controller-emulator and "
                  "pa10-tracker-emulator running as processes on it (give --tracker then)");
  add_embedded_options(*demo, o->d.embedded);
  demo->callback([o, &run] {
    run = [o] {
      const auto& stop = stop_on_signals();
      experiments::DemoOptions d = o->d;
      if (!o->robot.path.empty()) {
        // A URDF's tip link often lies on the last joint's axis, and a URDF names no reflector:
        // unless --reflector-in-tip placed one, the demo's goes kDemoReflectorOffsetM off that
        // axis, where a campaign can calibrate the joint. A YAML description's reflector is the
        // one it names (the shipped UR5e's, on its flange's origin, stays there).
        RobotSource source = o->robot;
        if (source.reflector_in_tip_m.empty() && is_urdf_file(source.path)) source.off_axis_reflector_m = kDemoReflectorOffsetM;
        d.robot = source.load();
      }
      const auto text = [](const std::string& s) {
        std::fputs(s.c_str(), stdout);
        std::fflush(stdout);
      };
      return experiments::run_demo(d, text, stop).interrupted ? 130 : 0;
    };
  });
  return demo;
}

}  // namespace pa10::tools
