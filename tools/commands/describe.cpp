// pa10cal describe: the YAML description of a robot (a URDF chain, or a YAML one) for a user to
// complete: what a URDF cannot say (tolerances, compliance, the tracker's place) as comments.
#include "commands.hpp"
#include "pa10/io/robot_io.hpp"

#include <cstdio>
#include <fstream>
#include <memory>

namespace pa10::tools {

CLI::App* add_describe(CLI::App& app, Action& run) {
  struct Opts {
    std::string out = "-";
  };
  auto o = std::make_shared<Opts>();
  auto* d = app.add_subcommand(
      "describe",
      "Write the YAML description of --robot (a URDF chain: its joints from --base-link to --tip-link, with the chosen or "
      "given --reference-posture and --workspace) for you to complete: tolerances, compliance, the tracker's place, gear "
      "ratios are left as comments to fill in (docs/robot-description.md). The file loads as --robot as it is.");
  auto robot = robot_option(*d, "Robot description");
  d->add_option("--out", o->out, "Output YAML, '-' = stdout")->capture_default_str();
  d->callback([o, robot, &run] {
    run = [o, robot] {
      const RobotDescription r = robot->load();
      std::string text = "# " + r.name + ": " + std::to_string(r.joint_count()) + " moving joints (q1 first, from the base), written by " +
                         "`pa10cal describe` from " + robot->path + ".\n" +
                         "# Joints are in the placement convention (each URDF joint origin and axis); rad and m throughout.\n" +
                         "# To complete (docs/robot-description.md):\n" +
                         "#  - base_in_tracker: where the base roughly is in the tracker frame (the calibration registers it).\n" +
                         "#  - reflector_in_flange: the reflector on the last link, off the last joint's axis.\n" +
                         "#  - tolerances: the manufacturing tolerances (1 sigma) and the unmodelled error, e.g.\n" +
                         "#      tolerances: {dh_length: 0.0005, dh_angle: 0.0005, base_length: 0.002, base_angle: 0.005, "
                         "reflector: 0.001, unmodelled: 0.00003}\n" +
                         "#  - compliance: the joints that bend under gravity (1-based), e.g. compliance: [2, 3]\n" +
                         "#  - gear_ratio per joint (the digital twin's transmission error; a URDF gives none: 100).\n" +
                         "#  - reference_posture and workspace: chosen or given above; change them to your arm's work.\n";
      text += io::robot_to_yaml(r) + "\n";
      if (o->out == "-") {
        std::fputs(text.c_str(), stdout);
      } else {
        std::ofstream f(o->out);
        if (!(f << text)) throw Error("cannot write " + o->out);
        std::printf("wrote %s (%d joints)\n", o->out.c_str(), r.joint_count());
      }
      return 0;
    };
  });
  return d;
}

}  // namespace pa10::tools
