// pa10cal export-urdf: the calibrated geometric chain as a URDF.
#include "commands.hpp"
#include "pa10/io/text_file.hpp"
#include "pa10/calib/urdf.hpp"

#include <cstdio>
#include <memory>

namespace pa10::tools {

CLI::App* add_export_urdf(CLI::App& app, Action& run) {
  struct Opts {
    std::string calibration, out;
    calib::UrdfOptions u;
  };
  auto o = std::make_shared<Opts>();
  auto* ur = app.add_subcommand("export-urdf",
                                "Write the calibrated geometric chain as a URDF for ROS / MoveIt / KDL: the tracker frame as the "
                                "root, the calibrated tracker->base pose, one revolute joint per calibrated DH row (position "
                                "limits from the robot description), the reflector as a fixed link. Method I terms and the "
                                "network cannot be expressed in a URDF and are left out (said in the file and on stderr).");
  ur->add_option("--calibration", o->calibration, "Calibration JSON")->required()->check(CLI::ExistingFile);
  ur->add_option("--out", o->out, "URDF file, '-' = stdout")->required();
  ur->add_option("--name", o->u.robot_name, "Robot name in the URDF (default: the calibration's robot)");
  ur->add_option("--velocity", o->u.velocity_rad_s, "Joint velocity limit written for every joint, rad/s (the description has none)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  ur->add_option("--effort", o->u.effort_nm, "Joint effort limit written for every joint, N m (0: not given)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  ur->callback([o, &run] {
    run = [o] {
      const auto c = io::load_calibration(o->calibration);
      const std::string x = calib::export_urdf(c, o->u);
      if (c.model().has_nongeometric() || c.network) {
        std::fprintf(stderr, "export-urdf: %s: the URDF holds the geometric chain only; this calibration's %s not in it "
                     "(the compensator applies them: pa10cal correct, pa10rt)\n",
                     o->calibration.c_str(), c.network ? "network is" : "Method I terms are");
      }
      io::write_text_file(o->out, x);
      return 0;
    };
  });
  return ur;
}

}  // namespace pa10::tools
